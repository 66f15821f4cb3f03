# The INDI-coupled robust NMPC with the online bound and the online model correction: INDI and
# the worker estimate the plant's pitch-spring and flap-effectiveness errors from INDI's
# disturbance estimate (docs/indi.md, "Model correction"), INDI's law uses the corrected flap and
# rejects what the corrected model does not explain, and the NMPC predicts with the corrected
# model. On the paper's plant it flies as the headline scheme; on a plant that is not its model
# it holds where the headline scheme keeps the LCO (docs/results.md, "Robustness to model error").
description: INDI-coupled robust NMPC, online wbar, online model correction, 4 m/s 1-cos gust
duration_s: 5.0
gust: {amplitude_mps: 4, frequency_hz: 2.0, start_s: 0.0}
parameters: paper
controller:
  scheme: indi_robust_nmpc
  nmpc_period_ticks: 1
  wbar: online
  model_correction: {law: rls, memory_s: 1.0}
bound:
  window_s: 0.15
  initial_wbar: 0
