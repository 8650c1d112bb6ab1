# The paper's study with active queries: each training pair maximizes the mutual information between
# the answer and the belief (never repeating a pair while others remain).
base: chappuis2024
name: infogain
description: chappuis2024 with information-gain queries instead of random pairs.
training:
  query: information_gain    # random | information_gain
