"""E2-VINS evaluation tools: ATE/RPE with evo, dynamicity quality against
ground-truth motion masks, paper-style tables and plots.

Modules (one purpose each):
  errors    -- the one exception type for bad input
  tum_io    -- read TUM trajectory files with file:line errors
  runs      -- find run folders, their labels and their ground truth
  metrics   -- alignment, ATE, RPE and the failure rule
  masks     -- ROC AUC of dynamicity maps and weight separation
  table     -- markdown / CSV tables
  plots     -- matplotlib figures (Agg backend)
  cli       -- the `tools/evaluate` command line (evaluate.py runs it)
  run_suite -- the `tools/run_suite` command line
"""
