# The textbook's coordinated turn on the seed fighter: the roll damper with an outer loop
# on the bank angle, aileron += K_p p + K_phi (phi - phi_c), and turn coordination by the
# rudder, rudder += K_r r_w + K_beta beta, driving sideslip to zero (the yaw-rate feedback
# washed out, 1 s, so that the steady turn's yaw rate is left alone). The reference phi_c
# enters through the outer-loop gain; phi/phi_c and the sideslip per unit phi_c during the
# turn are reported by `compare` (fcs_design.qualities.command_tracking). The pitch axis
# keeps the seed's damper. Graded by the same criteria as every problem: the bank-angle
# loop moves the spiral (the mode a bank-angle hold acts on), and the check grades it.
name: seed_fighter_turn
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
loop:
  washout: {yaw: {time_constant_s: 1.0}}
design:
  feedback: {pitch: [q], roll: [p, phi], yaw: [r, beta]}
  # the bank-angle loop's stiffness: at least 0.1 rad of aileron per rad of bank error (pole
  # matching, which poses the modes' bounds at least effort, would otherwise leave K_phi near
  # 0.02 once the roll mode is placed by the roll-ratchet guard: phi/phi_c then reaches only
  # 0.81 in 20 s; nothing in MIL-F-8785C asks for attitude tracking)
  limits: {K_phi: [0.1, 5.0]}
  # the LQG/LTR with seed_fighter_lqg.yaml's Bryson maxima of q and alpha
  lqg_ltr: {q_max_degps: 50.0, alpha_max_deg: 7.0}
