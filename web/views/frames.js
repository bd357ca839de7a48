// The mission frames the server renders (OSMesa): a layer at a step, with or without the
// trajectories, at a size.
export const LAYERS = ['truth', 'mean', 'uncertainty', 'knowledge', 'redundancy'];
// format: png (rendered by the server), svg (the same drawing) or csv (the layer's cells).
export const frameUrl = (id, step, layer, paths, size = '380x580', format = 'png') =>
  `/api/v1/missions/${id}/frames/${step}/${layer}${paths ? '+trajectories' : ''}.${format}${format === 'csv' ? '' : `?size=${size}`}`;
