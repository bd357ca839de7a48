// The georeferenced map view (Leaflet, served from web/node_modules): the lake's water cells
// coloured by the GP's mean or uncertainty at a step, each vehicle's track up to that step and
// its position (and a field mission's next waypoints), all placed by the map's georeference; no tiles unless the server was started
// with --tiles (it works offline with the outline and the cells alone). Fed by the mission's
// GeoJSON exports: map.geojson?step=K and trajectories.geojson.
import * as L from '/node_modules/leaflet/dist/leaflet-src.esm.js';
import { vehicleColour } from './chart.js';

// A perceptual ramp (viridis at five stops), v in [0, 1].
const RAMP = [
  [68, 1, 84],
  [59, 82, 139],
  [33, 145, 140],
  [94, 201, 98],
  [253, 231, 37],
];
export function ramp(v) {
  const x = Math.min(1, Math.max(0, Number.isFinite(v) ? v : 0)) * (RAMP.length - 1);
  const i = Math.min(RAMP.length - 2, Math.floor(x)),
    f = x - i;
  const c = RAMP[i].map((a, k) => Math.round(a + (RAMP[i + 1][k] - a) * f));
  return `rgb(${c[0]}, ${c[1]}, ${c[2]})`;
}

// Degrees clockwise from north going from a to b ([lat, lon] each), on a local flat map.
export function bearing(a, b) {
  const dx = (b[1] - a[1]) * Math.cos((a[0] * Math.PI) / 180),
    dy = b[0] - a[0];
  return ((Math.atan2(dx, dy) * 180) / Math.PI + 360) % 360;
}

export class MissionMap {
  // container: an element with a size; tiles: a tile URL template or '' for none.
  constructor(container, tiles) {
    this.map = L.map(container, { zoomSnap: 0.25, attributionControl: !!tiles });
    if (tiles) L.tileLayer(tiles, { maxZoom: 19, attribution: 'tiles: --tiles' }).addTo(this.map);
    this.cells = L.geoJSON(null, { style: () => ({ weight: 0, fillOpacity: 0.85 }) }).addTo(this.map);
    this.tracks = L.layerGroup().addTo(this.map);
    this.waypoints = L.layerGroup().addTo(this.map);
    this.boats = L.layerGroup().addTo(this.map);
    this.fitted = false;
    this.layer = 'mean';
    this.data = null;
    this.sds = [];
    // What a crew reads off a chart: the scale, where the pointer is, what the colours mean.
    L.control.scale({ metric: true, imperial: false, position: 'bottomleft' }).addTo(this.map);
    const cursor = L.control({ position: 'bottomright' });
    cursor.onAdd = () => L.DomUtil.create('div', 'map-cursor');
    cursor.addTo(this.map);
    this.cursorBox = cursor.getContainer();
    this.cursorBox.textContent = 'lon, lat under the pointer';
    this.map.on('mousemove', (e) => {
      this.cursorBox.textContent = `${e.latlng.lng.toFixed(5)}, ${e.latlng.lat.toFixed(5)}`;
    });
    const legend = L.control({ position: 'topright' });
    legend.onAdd = () => L.DomUtil.create('div', 'map-legend');
    legend.addTo(this.map);
    this.legendBox = legend.getContainer();
  }

  // The colour ramp of the layer shown, with its quantity and unit.
  drawLegend(layer) {
    // The cells carry the mission's unit when its readings have one (a field mission's
    // value_range): the ramp is the normalized 0-1 scale of that range.
    const unit = this.data?.features?.[0]?.properties?.unit;
    const scale = unit ? `0-1 of the readings' range (${unit})` : 'normalized, 0 to 1';
    const title = layer === 'uncertainty' ? `GP std (${scale})` : `GP mean (${scale})`;
    const top = layer === 'uncertainty' ? '≥ 0.19' : '1';
    const stops = [0, 0.25, 0.5, 0.75, 1].map((v) => ramp(v)).join(', ');
    this.legendBox.replaceChildren();
    const name = L.DomUtil.create('div', 'map-legend-title', this.legendBox);
    name.textContent = title;
    const bar = L.DomUtil.create('div', 'map-legend-bar', this.legendBox);
    bar.style.background = `linear-gradient(to right, ${stops})`;
    const ticks = L.DomUtil.create('div', 'map-legend-ticks', this.legendBox);
    for (const t of ['0', layer === 'uncertainty' ? '0.095' : '0.5', top])
      L.DomUtil.create('span', '', ticks).textContent = t;
  }

  // The cells at a step (a FeatureCollection from map.geojson), coloured by `layer`
  // ("mean": 0-1; "uncertainty": std / 0.19, as the frames draw it): one square per water
  // cell, or with `asImage` one image of the whole grid (a pixel per cell, land clear)
  // placed by the grid's corners (properties.grid: the map's georeference).
  showCells(collection, layer, asImage = false) {
    if (this.removed) return; // the view was left while its data was on its way
    this.data = collection;
    this.layer = layer;
    const value = (f) => (layer === 'uncertainty' ? f.properties.std / 0.19 : f.properties.mean);
    this.cells.clearLayers();
    if (this.overlay) this.overlay.remove();
    this.overlay = null;
    const grid = collection.properties?.grid;
    if (asImage && grid) {
      const canvas = document.createElement('canvas');
      canvas.width = grid.cols;
      canvas.height = grid.rows;
      const ctx = canvas.getContext('2d');
      for (const f of collection.features) {
        ctx.fillStyle = ramp(value(f));
        ctx.fillRect(f.properties.col, f.properties.row, 1, 1);
      }
      const [west, north] = grid.north_west,
        [east, south] = grid.south_east;
      this.overlay = L.imageOverlay(
        canvas.toDataURL('image/png'),
        [
          [south, west],
          [north, east],
        ],
        { opacity: 0.85, className: 'gp-overlay' },
      ).addTo(this.map);
      this.overlay.getElement().style.imageRendering = 'pixelated';
      this.map.getContainer().dataset.overlay = JSON.stringify([
        [south, west],
        [north, east],
      ]);
    } else {
      this.cells.addData(collection);
      this.cells.setStyle((f) => ({ weight: 0, fillOpacity: 0.85, fillColor: ramp(value(f)) }));
      delete this.map.getContainer().dataset.overlay;
    }
    this.drawLegend(layer);
    if (!this.fitted && collection.features.length) {
      const bounds = L.geoJSON(collection).getBounds();
      this.map.fitBounds(bounds, { padding: [8, 8], animate: false }); // no animation left running when the view is left
      this.fitted = true;
    }
  }

  // Each vehicle's track up to `step`, a dot where it is and its heading (trajectories.geojson).
  showTracks(collection, step, visible) {
    if (this.removed) return;
    this.tracks.clearLayers();
    if (!visible) return;
    this.sds = collection.features.map((f) => f.properties.sd);
    const colour = (i) => vehicleColour(this.sds, i);
    collection.features.forEach((f, i) => {
      // A vehicle that joined at step from_step has no point before it.
      const first = f.properties.from_step || 0;
      const points = f.geometry.coordinates
        .slice(0, Math.max(0, step + 1 - first))
        .map(([lon, lat]) => [lat, lon]);
      if (!points.length) return;
      L.polyline(points, { color: colour(i), weight: 2 }).addTo(this.tracks);
      const here = points[points.length - 1];
      // The heading: the direction of its last move, drawn ahead of the dot as long as that move.
      const from = [...points].reverse().find((p) => p[0] !== here[0] || p[1] !== here[1]);
      const label = f.properties.name || `agent ${f.properties.vehicle}`;
      let words = `${label} (SD ${f.properties.sd})`;
      if (from) {
        const ahead = [2 * here[0] - from[0], 2 * here[1] - from[1]];
        L.polyline([here, ahead], { color: '#1d2330', weight: 3, className: 'heading' }).addTo(this.tracks);
        words += `, heading ${Math.round(bearing(from, here))}°`;
      }
      L.circleMarker(here, { radius: 5, color: '#1d2330', weight: 1, fillColor: colour(i), fillOpacity: 1 })
        .bindTooltip(words)
        .addTo(this.tracks);
      // Its name beside it, always: above the dot for even vehicles, below for odd ones, so
      // that boats side by side (a fleet's starts often are) keep their names apart.
      L.marker(here, {
        icon: L.divIcon({
          className: 'vehicle-label',
          html: '',
          iconSize: null,
          iconAnchor: [-8, i % 2 ? -2 : 16],
        }),
        interactive: false,
        keyboard: false,
      })
        .addTo(this.tracks)
        .getElement().textContent = label;
    });
  }

  // A field mission's next waypoints (the plan's vehicles: position and waypoint, each with
  // lon and lat): a dashed leg from each vehicle to where it goes next, and, when the plan
  // was asked with a horizon (GET .../next?horizon=H), the rest of its route dotted.
  showWaypoints(vehicles) {
    if (this.removed) return;
    this.waypoints.clearLayers();
    vehicles.forEach((v, i) => {
      if (!v.waypoint || v.waypoint.lon === undefined || v.position?.lon === undefined) return;
      const to = [v.waypoint.lat, v.waypoint.lon];
      L.polyline([[v.position.lat, v.position.lon], to], {
        color: vehicleColour(this.sds.length === vehicles.length ? this.sds : vehicles.map(() => 0), i),
        weight: 2,
        dashArray: '4 4',
        className: 'next-leg',
      }).addTo(this.waypoints);
      L.circleMarker(to, {
        radius: 4,
        color: vehicleColour(this.sds.length === vehicles.length ? this.sds : vehicles.map(() => 0), i),
        weight: 2,
        fill: false,
        className: 'next-waypoint',
      })
        .bindTooltip(`${v.name}: next waypoint`)
        .addTo(this.waypoints);
      const rest = (v.route || [])
        .slice(1)
        .filter((m) => m.lon !== undefined)
        .map((m) => [m.lat, m.lon]);
      if (rest.length === 0) return;
      L.polyline([to, ...rest], {
        color: vehicleColour(this.sds.length === vehicles.length ? this.sds : vehicles.map(() => 0), i),
        weight: 1.5,
        dashArray: '1 5',
        className: 'route-leg',
      }).addTo(this.waypoints);
      rest.forEach((p, k) =>
        L.circleMarker(p, {
          radius: 2.5,
          color: vehicleColour(this.sds.length === vehicles.length ? this.sds : vehicles.map(() => 0), i),
          weight: 1,
          fill: false,
          className: 'route-waypoint',
        })
          .bindTooltip(`${v.name}: move ${k + 2} of ${rest.length + 1}`)
          .addTo(this.waypoints),
      );
    });
  }

  // The boats on a MAVLink link, as their autopilots report them (docs/field-link.md): each
  // where its GPS puts it (a square, unlike the steps' dots) and the route verified on it.
  // colours: the vehicles' colours by name.
  showBoats(boats, colours) {
    if (this.removed) return;
    this.boats.clearLayers();
    for (const b of boats) {
      if (!b.position) continue;
      const here = [b.position[1], b.position[0]];
      const colour = colours[b.name] || '#1d2330';
      if (b.uploaded.length)
        L.polyline([here, ...b.uploaded.map((p) => [p[1], p[0]])], {
          color: colour,
          weight: 2,
          opacity: 0.8,
          className: 'boat-route',
        }).addTo(this.boats);
      L.marker(here, {
        icon: L.divIcon({ className: `boat-marker boat-${b.state}`, html: '', iconSize: [12, 12] }),
        keyboard: false,
      })
        .bindTooltip(
          `${b.name} (MAVLink): ${b.state}, ${b.mode || 'no mode yet'}${b.battery_percent === null ? '' : `, battery ${b.battery_percent} %`}`,
        )
        .addTo(this.boats)
        .getElement().style.background = colour;
    }
  }

  remove() {
    this.removed = true;
    this.map.stop(); // a pan or zoom in flight would step a removed map
    this.map.remove();
  }
}
