# JSBSim's stock A-4 Skyhawk, designed and flown back in JSBSim itself:
#   python -m fcs_design.solve problems/jsbsim_a4.yaml
#   python -m fcs_design.fly problems/jsbsim_a4.yaml --out DIR
# Each condition is trimmed straight and level by JSBSim and linearised at the surfaces
# (after the A-4's own gearing); its stock yaw damper is taken out, so that ours replaces it.
name: jsbsim_a4
aircraft:
  jsbsim: A4
  remove: [fcs/yaw-damper-final]
flying_qualities: {class: IV, category: A}
conditions:
  - {name: FL100_M060, altitude_m: 3048.0, mach: 0.60}    # 10 000 ft
  - {name: FL300_M075, altitude_m: 9144.0, mach: 0.75}    # 30 000 ft
