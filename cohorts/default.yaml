# The default cohort of virtual subjects for `quadshake simulate`. Each value is a distribution:
#   {dist: uniform, low, high} | {dist: normal, mean, std, low, high} (clipped) | {dist: constant, value}
# Preferred parameters follow the optima the paper learned for its 25 subjects (Table II); hand
# impedance follows the plausible ranges of issue 3. Units are given per key.
name: default
groups:                      # shares of the female / male / undisclosed groups (sum to 1)
  female: 0.44               # 1, 11 of the paper's 25
  male: 0.56                 # 1, 14 of 25
  undisclosed: 0.0           # 1
preference:
  amplitude_cm: {dist: normal, mean: 4.94, std: 1.15, low: 0.0, high: 10.0}    # cm, ideal a
  frequency_hz: {dist: normal, mean: 2.11, std: 0.39, low: 0.0, high: 3.5}     # Hz, ideal f
  stiffness: {dist: normal, mean: 91.0, std: 21.7, low: 30.0, high: 200.0}     # N/m, ideal k
  weight_concentration: 1.0  # 1, Dirichlet α of the importance weights (1 = uniform on the simplex)
  beta: {dist: uniform, low: 5.0, high: 20.0}            # 1, softmax rationality of the answers
  lapse_rate: {dist: uniform, low: 0.0, high: 0.1}       # 1, share of answers given at random
  lead_share: 0.0            # 1, people who lead: a passive robot feels like their own shake
hand:
  passive_share: 0.1                                      # 1, people who hold still (no own motion)
  mass_kg: {dist: uniform, low: 1.0, high: 2.0}           # kg, hand + forearm
  stiffness_npm: {dist: uniform, low: 100.0, high: 600.0} # N/m, arm stiffness
  damping_s: {dist: uniform, low: 0.05, high: 0.1}        # s, arm damping = damping_s × stiffness
  delay_s: {dist: uniform, low: 0.1, high: 0.15}          # s, sensorimotor delay
  entrainment: {dist: uniform, low: 0.0, high: 0.3}       # 1, share of the oscillator's coupling
