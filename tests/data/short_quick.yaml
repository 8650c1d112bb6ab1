# The short protocol's pairs (3 training pairs, OPT, 2 validation pairs) with the tiny protocol's
# 0.6 s shakes: for the crash tests, which need two validation pairs and three beliefs but judge
# the records, not the handshakes' physics.
base: chappuis2024
name: short-quick-test
handshake:
  duration_s: 0.6          # s
  return_s: 0.2            # s
  grasp_timeout_s: 20.0    # s
training:
  pairs: 3                 # count
validation:
  pairs: 2                 # count
grasp:
  settle_s: 0.1            # s
  nominal_window_s: 0.2    # s
