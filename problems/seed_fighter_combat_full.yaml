# The seed in air combat with real loops (issue 19): Class IV, Category A, Flight Phase CO
# (seed_fighter_combat.yaml's Table VI row: zeta_d >= 0.4, zeta_d*omega_d >= 0.4,
# omega_d >= 1.0 rad/s at Level 1) on the loops of seed_fighter_full.yaml: first-order
# 20 rad/s actuators with their position and rate limits and a 1 s yaw-rate washout.
# Every criterion is graded, the cockpit criteria included, and designed for:
# - roll performance (3.3.4): the roll command gain designed with the dampers;
# - pitch-attitude bandwidth (MIL-STD-1797A 4.2.1.2): posed in the design (the phase of
#   theta per pilot input at 6.5 rad/s x 1.1 above -135 deg), which needs the angle of
#   attack fed back (K_alpha, stiffening): with q alone no gains reach 6.5 rad/s at C1-C2;
# - Gibson's dropback: a prefilter on the pitch stick cancelling the incidence zero 1/T_theta2;
# - roll-rate and bank oscillations (3.3.2.2, 3.3.2.3): re-solved with a moved Dutch-roll
#   damping target where the check fails.
name: seed_fighter_combat_full
aircraft: ../data/seed_fighter/aircraft.yaml
atmosphere: report
extrapolation: linear
flying_qualities:
  class: IV
  category: A
  flight_phase: CO
conditions:
  - {name: C1, altitude_m: 5000.0, mach: 0.8}
  - {name: C2, altitude_m: 8000.0, mach: 0.8}
  - {name: C3, altitude_m: 14000.0, mach: 1.4}
loop:
  actuators:
    elevator: {bandwidth_radps: 20.0, position_limit_deg: 25.0, rate_limit_degps: 60.0}
    aileron:  {bandwidth_radps: 20.0, position_limit_deg: 20.0, rate_limit_degps: 80.0}
    rudder:   {bandwidth_radps: 20.0, position_limit_deg: 30.0, rate_limit_degps: 60.0}
  washout: {yaw: {time_constant_s: 1.0}}
  sensors: {q: {lag_s: 0.0}, p: {lag_s: 0.0}, r: {lag_s: 0.0}}
  delay_s: 0.0
# The pilot's side (issue 19): full stick is each surface's position limit; the lateral
# stick reaches the aileron through a command gain designed with the dampers, so that the
# roll damper does not cost the roll performance of MIL-F-8785C 3.3.4 (Class IV, Category A);
# the pitch stick through a prefilter set per condition for Gibson's dropback.
# Stick-force gradients (the stick-force criteria, MIL-F-8785C 3.2.2.2.1 Table V and the 3.3.4
# roll-control force, Table X, both unverified): the seed's data have no feel system, so these
# are a feel-system choice, stated: 2 N per degree of lateral stick (40 N = 9 lb at full stick;
# a fighter's lateral stick is ~1-3 N/deg) and 6 N per degree of pitch stick (150 N = 34 lb at
# full aft stick), for which Fs/n is 4.2 / 8.3 / 9.6 lb/g at C1 / C2 / C3, inside Table V's
# Level 1 (centerstick, n_L = 7.33 g: 3.3 lb/g up to 9.1 / 13.4 / 12.4 lb/g); the fixed pitch
# command gain makes it grow with altitude (less load factor per stick degree).
pilot:
  roll: {stick_force_gradient_n_per_deg: 2.0, command: {designed: true, gain: 1.0, gain_limits: [0.5, 4.0]}}
  pitch: {stick_force_gradient_n_per_deg: 6.0, prefilter: {designed: true}}
  yaw: {}
design:
  feedback: {pitch: [q, alpha], roll: [p], yaw: [r]}
  pitch_bandwidth: {designed: true}
  lateral_response: {designed: true}
