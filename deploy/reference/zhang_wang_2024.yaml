# The published figures of Zhang & Wang, "Nonlinear incremental robust model predictive control
# for a nonlinear aeroservoelastic system" (IFASD 2024) that the study suites set beside their
# own (`gustguard-sim --suite paper|authority`, report.md and summary.json's wbar.paper). Read and
# validated by libs/study (published.cpp): every key below is required, no other key is allowed.

# Peak open-loop pitch at G = 4 m/s, 2 Hz [deg] (paper Fig. 4).
open_loop_peak_pitch_deg: 24.43

# Peak reductions against the open loop at G = 4 m/s [%] (sections 5.3, 5.4); negative: worse.
reductions_pct:
  nmpc: {plunge: -17.14, pitch: 6.54}
  robust_nmpc: {plunge: 11.23, pitch: 19.72}
  indi_robust_nmpc: {plunge: 20.69, pitch: 33.70}
  indi_robust_nmpc_online: {plunge: 20.69, pitch: 33.70}

# Offline residue bounds wbar [rad/s^2] (sections 5.1, 5.2, 5.4).
wbar:
  nmpc_6p67hz: 3500
  nmpc_100hz: 1200
  nmpc_100hz_in_text: 1260  # the same bound as the text also quotes it
  indi_robust_nmpc: 220
  reduction_100hz_vs_6p67hz_pct: 65.71
  reduction_indi_vs_100hz_pct: 81.67

# The tightened bounds the paper derives from them (eq. 21 with the +-5 deg margin) [deg].
tightening:
  B_a1_at_nmpc_6p67hz_deg: 10.55
  bound1_at_nmpc_6p67hz_deg: 9.45
  B_a2_at_nmpc_100hz_deg: 15.24
  bound2_at_nmpc_100hz_deg: 4.76
