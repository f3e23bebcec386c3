"""Analysis of sphero sweep archives: reading, seed combination, fits and the paper's figures.

Modules (each small, each with its own tests under analysis/tests):
  errors        the exceptions with the messages users see
  archive       reading sweep archives (and sphero-run task results) into one Dataset
  combine       seeds and repeated tasks at one (alpha, phi, gdot) into one estimate
  fitting       weighted least squares with covariance errors and chi^2/dof
  rheology_fits Herschel-Bulkley fits and phi_J from the yield stresses
  scaling       the critical-scaling fit of p and its stability scan over gdot_max
  jamming       quantities at phi_J (Z_J, contact-type fractions) by interpolation
  geometry      spine-spine distances, Lees-Edwards images, contacts and forces
  config_text   sphero text configurations
  tables        CSV tables (written and printed)
  plotting      common figure helpers (error bars, unconverged flags, PNG + PDF)
  figure_set    every figure of the paper the data allow
  synthetic     synthetic archives in the real layout, from known laws (tests, demos)
"""
