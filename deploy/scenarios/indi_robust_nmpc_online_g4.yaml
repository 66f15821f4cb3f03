# INDI-coupled robust NMPC with the online bound (paper 5.4): the sliding-window supremum of the
# pitch residue over t_s = 0.15 s sets the next tick's tightening. The headline scenario.
description: INDI-coupled robust NMPC, online wbar, 4 m/s 1-cos gust
duration_s: 5.0
gust: {amplitude_mps: 4, frequency_hz: 2.0, start_s: 0.0}
parameters: paper
controller:
  scheme: indi_robust_nmpc
  nmpc_period_ticks: 1
  wbar: online
bound:
  window_s: 0.15
  initial_wbar: 0
