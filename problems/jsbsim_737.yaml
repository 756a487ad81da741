# JSBSim's stock Boeing 737, Class III, Category A, designed and flown back in JSBSim:
#   python -m fcs_design.solve problems/jsbsim_737.yaml
#   python -m fcs_design.fly problems/jsbsim_737.yaml --out DIR
# Its stock yaw damper (fcs/yaw-damper-final into the rudder summer) is taken out: ours replaces it.
name: jsbsim_737
aircraft:
  jsbsim: "737"
  remove: [fcs/yaw-damper-final]
flying_qualities: {class: III, category: A}
conditions:
  - {name: FL200_M060, altitude_m: 6096.0, mach: 0.60}     # 20 000 ft
  - {name: FL350_M078, altitude_m: 10668.0, mach: 0.78}    # 35 000 ft
