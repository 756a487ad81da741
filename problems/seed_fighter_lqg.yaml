# The founding problem designed by LQG/LTR (the textbook's chapter 3): per condition and
# axis the LQR regulator (Bryson's weights), a Kalman filter on the laws' measured signals
# (q; p, r) with the fictitious noise q^2 B B^T at the plant input (loop-transfer recovery,
# q = 100), the compensator's modes faster than 100 rad/s residualised. Exported as a
# dynamic compensator (gains.json, gains.csv, fcs_jsbsim.xml) and flown by `fly`.
# The pitch-rate maximum is raised from Bryson's default 10 deg/s to 50 deg/s and the
# alpha maximum from 5 to 7 deg: with the defaults the short period is overdamped
# (zeta 2.3 at C1, Level 3); with these it is Level 1 at every condition (zeta_sp 0.86,
# 0.81, 0.67; at 30 deg/s it is Level 1 too, but split into two real roots at C1, which
# fly's fit of an oscillatory short period cannot take).
# The bank angle is not weighted (phi_max_deg 0) and the roll-rate maximum is raised from
# 30 to 100 deg/s (issue 21's fix): with Bryson's defaults the LQR is a bank-angle hold
# (phi_max 30 deg), so full stick (20 deg of aileron) settles at a 29 deg bank whatever the
# compensator; a damper leaves the bank to the pilot. With these weights the full-stick roll
# banks 90 deg in 1.24 / 1.29 / 1.25 s at C1-C3 (3.3.4, Level 1 <= 1.3 s). The estimator is
# told the pilot's commands (pilot_to_estimator, the default), so the response to the pilot
# is the LQR loop's.
name: seed_fighter_lqg
aircraft: ../data/seed_fighter/aircraft.yaml
atmosphere: report
extrapolation: linear
flying_qualities:
  class: IV
  category: A
conditions:
  - {name: C1, altitude_m: 5000.0, mach: 0.8}
  - {name: C2, altitude_m: 8000.0, mach: 0.8}
  - {name: C3, altitude_m: 14000.0, mach: 1.4}
design:
  designer: lqg_ltr
  lqg_ltr: {q_max_degps: 50.0, alpha_max_deg: 7.0, phi_max_deg: 0.0, p_max_degps: 100.0}
