// The paper's Table 4 as the experiment scripts read it: the three sensor-SD combinations and
// the D-DQL row, [RMSE_100, weighted peak RMSE_100] per combination.
export const COMBINATIONS = [
  [0.007, 0.02, 0.056, 0.091],
  [0.213, 0.381, 0.13, 0.197],
  [0.007, 0.02, 0.213, 0.13],
];
export const D_DQL = [
  [0.0267, 0.0623],
  [0.0808, 0.4396],
  [0.0338, 0.0766],
];

// The index of the combination whose SDs are `sds`, or -1.
export const combinationOf = (sds) =>
  COMBINATIONS.findIndex((c) => c.length === sds.length && c.every((v, k) => Math.abs(v - sds[k]) < 1e-9));
