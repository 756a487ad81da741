# The textbook's pitch-attitude hold on the seed fighter: the pitch damper with an outer
# loop on the pitch attitude, elevator += K_q q + K_theta (theta - theta_c). The
# reference theta_c enters through the outer-loop gain; its step response (theta/theta_c)
# is reported by `compare` (fcs_design.qualities.command_tracking). The lateral axis keeps
# the seed's dampers. Graded by the same criteria as every problem: the attitude loop
# moves the phugoid (it is the mode an attitude hold acts on), and the check grades it.
name: seed_fighter_pitch_hold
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
  feedback: {pitch: [q, theta], roll: [p], yaw: [r]}
  # the attitude loop's stiffness: at least 0.5 rad of elevator per rad of attitude error
  # (pole matching, which poses the modes' bounds at least effort, would otherwise leave
  # K_theta at 0: nothing in MIL-F-8785C asks for attitude tracking)
  limits: {K_theta: [0.5, 5.0]}
  # Bryson's maximum of theta for the LQR and LQG/LTR (0, unweighted, by default): an
  # attitude hold weights it; the LQG/LTR also with seed_fighter_lqg.yaml's q and alpha maxima
  lqr: {theta_max_deg: 5.0}
  lqg_ltr: {theta_max_deg: 5.0, q_max_degps: 50.0, alpha_max_deg: 7.0}
