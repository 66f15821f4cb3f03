# Nominal NMPC, a new plan every 10 ms tick (100 Hz), G = 4 m/s (paper 5.2). INDI compensation
# is off: indi passes the plan's input through, so the command path is the same in every scheme.
description: nominal NMPC at 100 Hz, 4 m/s 1-cos gust
duration_s: 5.0
gust: {amplitude_mps: 4, frequency_hz: 2.0, start_s: 0.0}
parameters: paper
controller:
  scheme: nmpc
  nmpc_period_ticks: 1
