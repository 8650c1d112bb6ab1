"""Analysis of study records: per-handshake metrics, cohort tables, statistics and figures.

metrics (amplitude, frequency, dtw, plv, mean_abs_torque, errors) · dtw (exact kernel) ·
handshake_metrics (one Recording CSV) · batch (many CSVs in worker processes) · loader (a sessions
folder → tidy DataFrames) · cohort, satisfaction, validation, passive, correlation, within_subject
(tables) · table, render (Table object, Markdown / LaTeX) · report (all tables, files) · figures ·
synthetic, synthetic_study (toy data with known answers). Nothing here imports study, cli or a robot.
"""
