# JSBSim's stock PA-28 (Piper Cherokee), Class I, Category B, designed and flown back in JSBSim:
#   python -m fcs_design.solve problems/jsbsim_pa28.yaml
#   python -m fcs_design.fly problems/jsbsim_pa28.yaml --out DIR
# Its short period is too stiff for Category B (CAP above 3.6): the pitch law feeds back
# alpha too, referenced to its value at engagement so that engaging steps no surface.
name: jsbsim_pa28
aircraft: {jsbsim: pa28}
flying_qualities: {class: I, category: B}
conditions:
  - {name: A1000_M013, altitude_m: 304.8, mach: 0.13}     # 1 000 ft
  - {name: A3000_M015, altitude_m: 914.4, mach: 0.15}     # 3 000 ft
design:
  feedback: {pitch: [q, alpha], roll: [p], yaw: [r]}
