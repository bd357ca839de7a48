// The field mission's planning map: the lake a mission would get (its water cells from
// POST /maps/preview) on Leaflet, the vehicles' starts as markers, and clicks on it handed
// to the form, which places the next vehicle there (snapped to its cell by the server).
// While an outline is being drawn, clicks add its corners instead.
import * as L from '/node_modules/leaflet/dist/leaflet-src.esm.js';
import { colour } from './chart.js';

export class PlanningMap {
  // container: an element with a size; tiles: a tile URL template or '' for none;
  // onClick(lon, lat): a click on the map.
  constructor(container, tiles, onClick) {
    this.map = L.map(container, { zoomSnap: 0.25, attributionControl: !!tiles });
    if (tiles) L.tileLayer(tiles, { maxZoom: 19, attribution: 'tiles: --tiles' }).addTo(this.map);
    this.cells = L.geoJSON(null, {
      style: () => ({ weight: 0, fillOpacity: 0.55, fillColor: '#3b7dd8' }),
    }).addTo(this.map);
    this.starts = L.layerGroup().addTo(this.map);
    this.sketch = null; // the outline being drawn (a polygon from its first corner on)
    this.corners = null; // [[lon, lat], ...] while drawing, else null
    this.map.on('click', (e) => {
      if (!this.corners) return onClick(e.latlng.lng, e.latlng.lat);
      this.corners.push([e.latlng.lng, e.latlng.lat]);
      const latLngs = this.corners.map(([lon, lat]) => [lat, lon]);
      if (this.sketch) this.sketch.setLatLngs(latLngs);
      else
        this.sketch = L.polygon(latLngs, {
          color: '#b3261e',
          weight: 2,
          dashArray: '4 4',
          fillOpacity: 0.1,
          className: 'outline-sketch',
        }).addTo(this.map);
      return undefined;
    });
  }

  // Drawing an outline by hand: each click a corner, in order along the shore.
  startOutline() {
    this.corners = [];
    if (this.sketch) this.sketch.remove();
    this.sketch = null;
    this.map.getContainer().classList.add('drawing');
  }

  get drawing() {
    return this.corners !== null;
  }

  // The corners clicked, and drawing ends (the sketch stays until the next one starts).
  finishOutline() {
    const corners = this.corners || [];
    this.corners = null;
    this.map.getContainer().classList.remove('drawing');
    return corners;
  }

  // The water cells of a preview (a FeatureCollection of squares), the view fitted to them.
  showLake(cells) {
    if (this.removed) return; // the view was left while the preview was on its way
    this.cells.clearLayers();
    this.cells.addData(cells);
    if (cells.features.length)
      this.map.fitBounds(this.cells.getBounds(), { padding: [8, 8], animate: false });
  }

  // starts: [{name, lon, lat}], one marker each in the vehicle's colour.
  showStarts(starts) {
    if (this.removed) return;
    this.starts.clearLayers();
    starts.forEach((s, i) => {
      if (s.lon === undefined) return;
      L.circleMarker([s.lat, s.lon], {
        radius: 6,
        color: colour(i),
        weight: 2,
        fillOpacity: 0.9,
        className: 'start-marker',
      })
        .bindTooltip(`${s.name}: start`)
        .addTo(this.starts);
    });
  }

  remove() {
    this.removed = true;
    this.map.stop(); // a pan or zoom in flight would step a removed map
    this.map.remove();
  }
}
