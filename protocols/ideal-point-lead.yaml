# The ideal-point variant with a learner that knows people may lead a passive robot: for every
# sample it also learns λ in [0, 1], how much a passive handshake feels like the person's own
# preferred shake (docs/learning.md). Otherwise as protocols/ideal-point.yaml.
base: ideal-point
name: ideal-point-lead
description: ideal-point model with a lead term for passive handshakes, continuous optimum, information gain.
learner:
  model: ideal_point_lead    # linear | ideal_point | ideal_point_lead
