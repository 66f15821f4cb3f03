# Open loop, 1-cos gust of G = 2 m/s at 2 Hz from t = 0, zero initial state (docs/model.md figures).
description: open-loop response to a 2 m/s 1-cos gust
duration_s: 5.0
gust:
  amplitude_mps: 2
  frequency_hz: 2.0
  start_s: 0.0
parameters: paper
controller:
  scheme: open_loop
