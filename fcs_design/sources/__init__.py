"""Where an aircraft's linear models come from besides our own tables: a JSBSim aircraft, trimmed and linearised.

Below the input layer (a problem file's ``aircraft: {jsbsim: ...}`` is read through it)
and above the plant, the laws and the design, whose types it fills.
"""
