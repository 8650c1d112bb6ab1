# A shorter training phase: 6 pairs instead of 10 (does the subject's time buy a better optimum?).
base: chappuis2024
name: six-pairs
description: chappuis2024 with 6 training pairs.
training:
  pairs: 6                   # count
