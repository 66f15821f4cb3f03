# Nominal NMPC, a plan every 150 ms applied over its whole 15-step horizon: the paper's "6.67 Hz"
# of section 5.1, where the control horizon equals the prediction horizon.
description: nominal NMPC, plan applied over 15 ticks (6.67 Hz), 4 m/s 1-cos gust
duration_s: 5.0
gust: {amplitude_mps: 4, frequency_hz: 2.0, start_s: 0.0}
parameters: paper
controller:
  scheme: nmpc
  nmpc_period_ticks: 15
