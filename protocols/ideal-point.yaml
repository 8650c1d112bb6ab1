# An ideal-point model, R(x) = −Σ w_k (x_k − x*_k)², whose optimum can lie inside the ranges, with
# information-gain queries and a rationality closer to what careful subjects show.
base: chappuis2024
name: ideal-point
description: ideal-point model, continuous optimum with 90 % credible intervals, information gain.
training:
  query: information_gain    # random | information_gain
learner:
  model: ideal_point         # linear | ideal_point | ideal_point_lead
  optimum: continuous        # candidates | continuous
  beta: 10.0                 # 1, softmax rationality
