# Open loop, 1-cos gust of G = 3 m/s at 2 Hz from t = 0, zero initial state (docs/model.md figures).
description: open-loop response to a 3 m/s 1-cos gust
duration_s: 5.0
gust:
  amplitude_mps: 3
  frequency_hz: 2.0
  start_s: 0.0
parameters: paper
controller:
  scheme: open_loop
