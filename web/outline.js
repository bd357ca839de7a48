// The lake outlines a field crew brings, read in the page: GeoJSON, KML (through
// @tmcw/togeojson, served from web/node_modules) or the inclusion geofence polygon of a
// QGroundControl .plan, each as one GeoJSON Polygon or MultiPolygon geometry for the
// server to rasterize (POST /maps/preview, then the mission's "map" upload).
import { kml } from '/node_modules/@tmcw/togeojson/dist/togeojson.es.mjs';

// The outline in `text`, a file named `fileName`; throws an Error that says what is wrong.
export function outlineFromText(fileName, text) {
  if (fileName.toLowerCase().endsWith('.kml')) {
    const doc = new DOMParser().parseFromString(text, 'application/xml');
    if (doc.getElementsByTagName('parsererror').length)
      throw new Error(`${fileName}: not a KML file (its XML does not parse)`);
    return firstPolygon(kml(doc), fileName);
  }
  let json;
  try {
    json = JSON.parse(text);
  } catch {
    throw new Error(`${fileName}: not JSON (expected GeoJSON, KML or a QGroundControl .plan)`);
  }
  if (json && json.fileType === 'Plan') return planGeofence(json, fileName);
  return firstPolygon(json, fileName);
}

// A .plan's geofence: "geoFence": {"polygons": [{"inclusion": true, "polygon": [[lat, lon], ...]}]}.
function planGeofence(plan, fileName) {
  const fence = (plan.geoFence?.polygons || []).find((p) => p.inclusion !== false);
  if (!fence || !Array.isArray(fence.polygon) || fence.polygon.length < 3)
    throw new Error(
      `${fileName}: the .plan has no inclusion geofence polygon (in QGroundControl: Plan, Fence, Polygon Fence)`,
    );
  const ring = fence.polygon.map(([lat, lon]) => [lon, lat]);
  ring.push(ring[0]);
  return { type: 'Polygon', coordinates: [ring] };
}

function firstPolygon(geojson, fileName) {
  const geometries =
    geojson?.type === 'FeatureCollection'
      ? (geojson.features || []).map((f) => f.geometry)
      : geojson?.type === 'Feature'
        ? [geojson.geometry]
        : [geojson];
  const found = geometries.find((g) => g && (g.type === 'Polygon' || g.type === 'MultiPolygon'));
  if (!found)
    throw new Error(`${fileName}: no Polygon in it (the lake's outline must be a Polygon or MultiPolygon)`);
  return found;
}

// A map name from a file name: "Lago Ypacaraí.kml" -> "lago-ypacara".
export function mapNameOf(fileName) {
  const base = fileName
    .replace(/\.[^.]*$/, '')
    .toLowerCase()
    .replace(/[^a-z0-9]+/g, '-')
    .replace(/^-+|-+$/g, '');
  return (base || 'lake').slice(0, 32);
}
