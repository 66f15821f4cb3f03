# Disturbance-aware NMPC: the INDI-coupled robust NMPC whose prediction carries INDI's
# disturbance estimate over the horizon (docs/nmpc.md "Disturbance-aware prediction"); INDI
# rejects what the plan did not foresee, and the residue is that prediction's error. The estimate
# decays over the horizon with a 0.02 s time constant: the law that holds every gust the
# INDI-coupled scheme holds (docs/results.md, sections 4 and 6).
description: disturbance-aware NMPC at 100 Hz, offline wbar, 4 m/s 1-cos gust
duration_s: 5.0
gust: {amplitude_mps: 4, frequency_hz: 2.0, start_s: 0.0}
parameters: paper
controller:
  scheme: disturbance_aware_nmpc
  nmpc_period_ticks: 1
  wbar: 1200
  disturbance_aware_nmpc: {law: decay, decay_s: 0.02}
