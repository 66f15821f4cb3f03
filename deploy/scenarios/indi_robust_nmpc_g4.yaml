# INDI-coupled robust NMPC (paper 5.3): INDI rejects what the flap can of the estimated
# disturbance around the NMPC's plan; the tightening uses an offline bound.
description: INDI-coupled robust NMPC at 100 Hz, offline wbar, 4 m/s 1-cos gust
duration_s: 5.0
gust: {amplitude_mps: 4, frequency_hz: 2.0, start_s: 0.0}
parameters: paper
controller:
  scheme: indi_robust_nmpc
  nmpc_period_ticks: 1
  wbar: 1200
