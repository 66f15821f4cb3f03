# Robust NMPC with the pitch constraints tightened by eq. 21 from an offline bound wbar (paper
# 5.3). 1200 rad/s^2 is the paper's 100 Hz figure; `--suite paper` uses the bound it identifies.
description: robust NMPC at 100 Hz, offline wbar, 4 m/s 1-cos gust
duration_s: 5.0
gust: {amplitude_mps: 4, frequency_hz: 2.0, start_s: 0.0}
parameters: paper
controller:
  scheme: robust_nmpc
  nmpc_period_ticks: 1
  wbar: 1200
