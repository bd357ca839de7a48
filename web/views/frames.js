// The mission frames the server renders (OSMesa): a layer at a step, with or without the
// trajectories, at a size.
export const LAYERS = ['truth', 'mean', 'uncertainty', 'knowledge', 'redundancy'];
export const frameUrl = (id, step, layer, paths, size = '380x580') =>
  `/api/v1/missions/${id}/frames/${step}/${layer}${paths ? '+trajectories' : ''}.png?size=${size}`;
