# The study of Chappuis, Bellegarda, Ijspeert (EPFL), "Learning Human-Robot Handshaking Preferences
# for Quadruped Robots" (arXiv 2406.19893), as quadshake runs it. Every value carries its unit.
name: chappuis2024
description: >-
  The paper's protocol: 15 candidates (12 random + 3 passive), 10 training pairs drawn at random,
  the optimized handshake rated happy / neutral / displeased, then 6 ablation pairs.

parameters:
  amplitude_cm: {min: 1.0, max: 10.0}     # cm, foot oscillation amplitude a
  frequency_hz: {min: 1.0, max: 3.5}      # Hz, oscillation frequency f
  stiffness: {min: 30.0, max: 200.0}      # N/m, Cartesian Kp = k·I3

handshake:
  duration_s: 3.0            # s, shaking time per handshake
  return_s: 1.0              # s, back to the nominal paw position after shaking
  grasp_timeout_s: 60.0      # s, waiting for a grasp before the trial is reported as not grasped

candidates:
  random: 12                 # count, uniform in the parameter ranges, seeded per subject
  passive_stiffness: [30.0, 115.0, 200.0]   # N/m, passive handshakes have a = f = 0

training:
  pairs: 10                  # count, A/B comparisons in phase 1
  query: random              # random | information_gain
  counterbalance: true       # randomise which candidate plays A and which plays B

optimized:
  rating: [happy, neutral, displeased]

validation:
  pairs: 6                   # count, optimized vs one parameter perturbed
  blind: true                # the operator's screen does not say which side is the optimum
  perturbations:
    amplitude_cm: 2.0        # cm, ± on the optimum
    frequency_hz: 0.5        # Hz, ±
    stiffness: 40.0          # N/m, ±
  at_edge: inward            # inward | clip: a change leaving the range goes inward by 2δ, or is
                             #   clipped to the edge (docs/paper.md); a passive optimum starts
                             #   from the gentlest active handshake (a_min, f_min, k)

controller:
  rate_hz: 1000              # Hz, control loop
  kd_ratio: 0.02             # s, Cartesian Kd = kd_ratio · Kp
  kd_joint: 0.8              # N·m·s/rad, joint damping on the FR leg

grasp:
  detector: ratio            # ratio (the paper's rule) | deviation (sees pushes as well as pulls)
  threshold: 1.5             # ratio, |τ| > 150 % of |τ_nominal|
  min_joints: 2              # count, of the 3 FR joints
  nominal_window_s: 1.0      # s, nominal torques averaged while waiting
  settle_s: 1.0              # s, ignore torques this long after the paw reaches its pose
  debounce_s: 0.02           # s, the condition must hold this long
  ratio_floor_nm: 0.3        # N·m, least rise over |τ_nom| (waiting torques are 0.2–0.7 N·m, so 150 %
                             #   alone is 0.1–0.35 N·m): 0 = the paper's rule; 0.3 from bench/bench_grasp.py
                             #   (no false trip at 0.2 N·m correlated tauEst noise, +25 ms latency)

learner:
  model: linear              # linear (the paper, APReL) | ideal_point
  beta: 1.0                  # 1, softmax rationality (APReL's default)
  samples: 100               # count, Metropolis–Hastings samples kept
  burnin: 200                # count, steps discarded
  thin: 20                   # count, keep one step in thin
  proposal_std: 0.05         # 1, Gaussian random-walk step on the unit sphere
  equal_answers: ignore      # ignore | weak, how "about equal" answers enter the belief
  optimum: candidates        # candidates (the paper) | continuous (ideal-point model only)
  sampler: resample_move     # resample_move (100 short chains, 2000 MH steps/update, closer to the
                             #   exact posterior) | single_chain (APReL's chain as we transcribed it:
                             #   bit-identical to our own transcription, learning/reference.py)
