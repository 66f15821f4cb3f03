# Preview NMPC: the disturbance-aware scheme with a gust sensor ahead of the wing (a nose-boom
# vane, a Doppler LIDAR; docs/nmpc.md "Preview of the gust"). The sensor sees the gust 100 ms
# before it reaches the wing, lags it by a 50 Hz first-order filter and adds white noise of 5 %
# of the gust amplitude; the NMPC predicts with that preview where it reaches (100 of the 150 ms
# horizon) and with INDI's estimate, decaying over 0.02 s, beyond it and whenever the preview is
# stale. The worker averages the reports over 20 ms around each time it predicts at and takes a
# previewed gust within 0.15 m/s of still air as still air (the noise, averaged, is 0.044 m/s):
# noise in calm air would otherwise keep the flap moving. INDI rejects what the plan did not
# foresee; the residue is the prediction's error.
description: preview NMPC at 100 Hz, gust sensor 100 ms ahead, 5 % noise, offline wbar, 4 m/s 1-cos gust
duration_s: 5.0
gust: {amplitude_mps: 4, frequency_hz: 2.0, start_s: 0.0}
parameters: paper
controller:
  scheme: preview_nmpc
  nmpc_period_ticks: 1
  wbar: 1200
  preview_nmpc: {decay_s: 0.02, smooth_ms: 20, deadband_mps: 0.15}
sensors:
  gust_preview: {lead_ms: 100, noise_fraction: 0.05, bandwidth_hz: 50, rate_hz: 1000, seed: 1}
