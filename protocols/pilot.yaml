# A short pilot of the paper's study, for demos, dry runs at the bench and quick in-silico checks:
# the same candidates, model and rules, fewer pairs and shorter handshakes.
base: chappuis2024
name: pilot
description: chappuis2024 shortened for dry runs and demos (4 + 2 pairs, 1.5 s handshakes).
handshake:
  duration_s: 1.5            # s
  return_s: 0.5              # s
training:
  pairs: 4                   # count
validation:
  pairs: 2                   # count
grasp:
  settle_s: 0.5              # s
  nominal_window_s: 0.5      # s
