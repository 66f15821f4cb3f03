# The `paper` parameter set: the 2-D pitch-plunge wing section with trailing-edge flap of
# Zhang & Wang (IFASD 2024), eq. 1-5. The values are the Texas A&M nonlinear aeroelastic test
# apparatus (NATA) values (Ko, Strganac et al.; Platanitis & Strganac), as fixed by the project's
# model specification (docs/model.md). Every entry: value, unit, source.
name: paper
description: Zhang & Wang (IFASD 2024) wing section, Texas A&M NATA parameters
gust_coupling: paper   # paper: M_k = k_a(a_w) a_w; aero_only: M_k = k_a(alpha) alpha

U:        {value: 15,      unit: m/s,      source: "paper, section 4.1"}
rho:      {value: 1.225,   unit: kg/m^3,   source: "ISA sea level"}
b:        {value: 0.135,   unit: m,        source: "NATA semichord (Platanitis & Strganac)"}
s:        {value: 0.6,     unit: m,        source: "NATA span"}
a_e:      {value: -0.6847, unit: "-",      source: "NATA elastic axis, fraction of semichord from mid-chord"}
m_t:      {value: 12.387,  unit: kg,       source: "NATA plunging mass"}
m_w:      {value: 2.049,   unit: kg,       source: "NATA wing mass"}
x_cg:     {value: 0.0873,  unit: m,        source: "NATA centre of mass behind the leading edge; x_a = (x_cg - (b + a_e b)) / b = 0.3313667"}
I_cg:     {value: 0.0517,  unit: kg m^2,   source: "NATA; I_a = I_cg + m_w x_a^2 b^2 = 0.0558004"}
c_h:      {value: 27.43,   unit: kg/s,     source: "NATA plunge damping"}
c_a:      {value: 0.036,   unit: kg m^2/s, source: "NATA pitch damping"}
k_h0:     {value: 2844.4,  unit: N/m,      source: "NATA; the paper prints 2844 (eq. 2)"}
k_h2:     {value: 0.9,     unit: 1/m^2,    source: "paper eq. 2: k_h = k_h0 (1 + 0.9 h^2)"}
k_a:      {value: [2.82, -22.1, 1315.5, -8580, 17289.7], unit: N m/rad, source: "paper eq. 3: k_a = c0 (1 + c1 a + c2 a^2 + c3 a^3 + c4 a^4)"}
c_la:     {value: 6.28,    unit: 1/rad,    source: "NATA lift slope"}
c_lb:     {value: 3.358,   unit: 1/rad,    source: "NATA flap lift effectiveness"}
c_mb:     {value: -0.635,  unit: 1/rad,    source: "NATA flap moment effectiveness"}
w_c:      {value: 60,      unit: rad/s,    source: "paper eq. 4, actuator cutoff"}
beta_max: {value: 0.17453292519943295, unit: rad, source: "paper section 2.1: |beta|, |beta_c| <= 10 deg"}
