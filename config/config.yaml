# cradle workflow configuration: studies, and optional inline additions to the data files.
#
# Units are in the keys: p_gt_Pa (absolute), velocity_m_s (striker impact speed v0), x_f23_um;
# a Stokes window is st_range: [lower, upper]. Validated before any job runs, every section
# and key, by cradle.config.validate (physics, names, ranges); docs/configuration.md documents
# every key and the conventions.
#
# YAML note: PyYAML reads 5.5e8 (no sign in the exponent) as text; cradle accepts such
# numeric strings, but 5.5e+8 is the portable spelling.

# Where materials.yaml, oils.yaml and cases.yaml live (relative to the working directory).
data_dir: config

# Inline extensions, merged over the data files (same keys and units as those files):
# materials: {my_glass: {dry_restitution: 0.97, youngs_modulus_GPa: 63, poisson_ratio: 0.2,
#                        density_kg_m3: 2500, radius_mm: 12.7, roughness_um: 1.0}}
# oils: {my_oil: {viscosity_cP: 1000, density_kg_m3: 970, surface_tension_N_m: 0.0215}}
# cases: {three_body: {my_case: {material: my_glass, oil: my_oil, x0_12_um: 300,
#                                x0_23_um: 10, x_excess_23_um: 1100}}}

# Budget: every study's cost (lanes = cases x models x p_gt x velocity [x x_f23], and CPU
# hours from each solver's cost per lane) is estimated before any job and refused above it.
# limits: {max_lanes: 20000000, max_cpu_hours: 48}

# Jobs: a study whose estimated CPU is under a minute runs as one job (`jobs: auto`, the
# default); `jobs: split` gives one job per case (and per p_gt / velocity block) plus an
# aggregate, for studies worth spreading over cores or nodes; `jobs: single` forces one job.
studies:
  # Table 2 of Donahue et al. (2010): every three-body case under the current model.
  # The grid spans 0.02-5 m/s so that every predicted transition of the literal model
  # (about 0.6-1.5 m/s) lies inside it. Outputs: results/table2.nc, .csv, .md.
  table2:
    description: Table 2, all eight three-body cases, current model, p_gt = 5.5e8 Pa
    cases: [hmu_cs_tk, hmu_cs_tn, hmu_ss_tk, hmu_ss_tn, lmu_cs_tk, lmu_cs_tn, lmu_ss_tk, lmu_ss_tn]
    models: [current]
    solver: closed_form
    p_gt_Pa: [5.5e+8]
    velocity_m_s: {min: 0.02, max: 5.0, count: 1200, spacing: log}
    velocity_blocks: 1
    table: true

  # ---- Figures 5, 8, 10-12: every three-body case under the current
  # model, the no-bridge variant (Figure 5 thin lines) and modified DRG (Figure 8 thin
  # lines). Linear grid: the e_w figures have linear St axes; 0.01-5.5 m/s is St up to
  # about 20 at 12000 cP and 47 at 5120 cP (figures clip at figures.st_max).
  fig_threebody:
    description: Figures 5, 8, 10-12, all eight cases, current / no-bridge / modified DRG, p_gt = 5.5e8 Pa
    cases: [hmu_cs_tk, hmu_cs_tn, hmu_ss_tk, hmu_ss_tn, lmu_cs_tk, lmu_cs_tn, lmu_ss_tk, lmu_ss_tn]
    models: [current, no-bridge, drg2002]
    solver: closed_form
    p_gt_Pa: [5.5e+8]
    velocity_m_s: {min: 0.01, max: 5.5, count: 400, spacing: linear}
    velocity_blocks: 1
  # Figure 7: the two wetted two-body cases, modified DRG and current (closed form).
  fig07:
    description: Figure 7, two-body cases, modified DRG and current model, p_gt = 5.5e8 Pa
    cases: [tb_hmu_ss, tb_lmu_cs]
    models: [drg2002, current]
    solver: closed_form
    p_gt_Pa: [5.5e+8]
    velocity_m_s: {min: 0.005, max: 8.0, count: 400, spacing: linear}
    velocity_blocks: 1
  # Figure 7, KD (2006) curves: the formal EHD solver costs seconds per speed, so six
  # speeds per case (St 2.5-30: K = 0.265 m/s for tb_hmu_ss, 0.116 m/s for tb_lmu_cs).
  fig07_kd_hmu:
    description: Figure 7, KD (2006) formal EHD model, tb_hmu_ss, St 2.5-30
    cases: [tb_hmu_ss]
    models: [kd2006]
    solver: ehd
    p_gt_Pa: [5.5e+8]
    velocity_m_s: {min: 0.662, max: 7.94, count: 6, spacing: linear}
    velocity_blocks: 1
  fig07_kd_lmu:
    description: Figure 7, KD (2006) formal EHD model, tb_lmu_cs, St 2.5-30
    cases: [tb_lmu_cs]
    models: [kd2006]
    solver: ehd
    p_gt_Pa: [5.5e+8]
    velocity_m_s: {min: 0.290, max: 3.475, count: 6, spacing: linear}
    velocity_blocks: 1
  # ---- Simultaneous three-body model (workflow/rules/simultaneous.smk): the eight
  # Table 2 cases, series (current, closed form) and simultaneous, 200 speeds each, on the
  # e_w figures' linear grid. Part of the default run; `snakemake -c2 simultaneous` builds it alone.
  simultaneous:
    description: Table 2 cases, series (current) against simultaneous three-body model, p_gt = 5.5e8 Pa
    cases: [hmu_cs_tk, hmu_cs_tn, hmu_ss_tk, hmu_ss_tn, lmu_cs_tk, lmu_cs_tn, lmu_ss_tk, lmu_ss_tn]
    models: [current, simultaneous]   # no `solver:`: each model runs its own (closed_form, simultaneous)
    p_gt_Pa: [5.5e+8]
    velocity_m_s: {min: 0.01, max: 5.5, count: 200, spacing: linear}
  # ---- A chain study (docs/chains.md, "Chain studies in studies:"): a sphere on a wetted
  # wall, hµ_cs_tk as a chain of three and a Stokes' cradle of five, under the current and
  # no-bridge models, one job per case. Not part of the default run:
  # `snakemake -c1 results/chain_sweep.md` builds results/chain_sweep.nc and its table
  # (.csv, .md: per contact e_w and the partition).
  chain_sweep:
    description: chain cases (sphere on a wall, three and five spheres), current and no-bridge models
    cases: [wall_tb_hmu_ss, chain_hmu_cs_tk, cradle5_hmu_cs_tk]
    models: [current, no-bridge]
    p_gt_Pa: [4.0e+8, 5.5e+8]
    velocity_m_s: {min: 0.05, max: 5.0, count: 40, spacing: log}
    table: true
    default: false

# ---- Figures 5-12 and the reproduction report (workflow/rules/figures.smk; README
# "Figures and reproduction report"). Validated by cradle.config.figures.check_figure_config.
figures:
  threebody_study: fig_threebody
  twobody_studies: [fig07, fig07_kd_hmu, fig07_kd_lmu]
  table_study: table2
  # Figure 8 cases, per the reading of the caption erratum in the README: (a) hmu_cs_tk,
  # (b) lmu_cs_tn. The other reading is hmu_ss_tk / lmu_ss_tn: edit this line.
  fig08_cases: [hmu_cs_tk, lmu_cs_tn]
  st_max_threebody: 20     # upper St of the three-body e_w figures (dimensionless)
  st_max_twobody: 30       # upper St of Figure 7
  # St_c and traced outcome changes of every case and model (bracket on a log grid, bisect)
  critical: {st_range: [0.05, 200], n_grid: 250, rtol: 1.0e-10}
  fig06:
    case: hmu_cs_tk
    model: current
    p_gt_Pa: 5.5e+8
    x_f23_um: {min: 10, max: 10000, count: 40}   # log rows; x_0,2-3 and x_excess,2-3 rows added
    stokes: {st_range: [0.1, 100], n_grid: 120, rtol: 1.0e-9}
  fig09:
    case: lmu_cs_tn
    model: current
    p_gt_Pa: {min: 1.0e+8, max: 2.0e+9, count: 60}  # log rows, Pa; 3e8, 4e8, 5.5e8, 7e8 rows added
    stokes: {st_range: [0.1, 100], n_grid: 150, rtol: 1.0e-9}

# ---- Uncertainty of the regime map (workflow/rules/uncertainty.smk; README "Uncertainty of
# the regime map"). Each study: outcome sets over an input box, per case and St. Input keys
# carry their unit (x0_23_um, p_gt_Pa, viscosity_cP, ...); a range is {lower, upper},
# {relative}, {minus, plus} or a mix; lower: roughness approaches x_b. Validated by
# cradle.config.uncertainty.studies_from_config before any job runs.
uncertainty:
  # The paper's ranges for the Table 2 cases: x_0,2-3 from x_b to its value + 10 um
  # (section 2.2), p_gt 4e8-7e8 Pa (section 3.4). Decides claim 11; Table 2 robustness.
  table2:
    description: Table 2 cases, x_0,2-3 in [x_b, x_0,2-3 + 10 um], p_gt in [4e8, 7e8] Pa, current model
    model: current
    cases: all
    p_gt_Pa: 5.5e+8          # nominal
    st_range: [0.2, 100]     # nominal 1-2 Stokes number (eq 1)
    n_stokes: 160            # log St grid per box point; changes located by k-section to rtol
    rtol: 1.0e-6
    inputs:
      x0_23_um: {lower: roughness, plus: 10, samples: 9}
      p_gt_Pa: {lower: 4.0e+8, upper: 7.0e+8, samples: 9}
    refine_levels: 3         # compass-search levels at every band edge (spacing / 2, / 4, / 8)
    n_check: 16              # Halton check points

# ---- Calibration (workflow/rules/calibration.smk; README "Calibration"). For each case, the
# region of the (p_gt, x_0,2-3) plane in which the model's outcome sequence inside the
# experimental velocity range equals the observed one. Every key is optional (defaults shown).
# Validated by cradle.config.calibration.settings_from_config before any job runs.
calibration:
  model: current
  cases: all
  p_gt_Pa: {lower: 1.0e+8, upper: 1.0e+9, count: 81}   # log rows, absolute Pa; 4e8, 5.5e8, 7e8 added
  x0_23_um: {plus: 10, step: 1.0}   # x_0,2-3 from x_b to the measured value + plus, in steps of `step`
  n_stokes: 16                      # log St grid over the experimental range, then k-section
  rtol: 1.0e-3
  k_section: 16

# ---- Simultaneous three-body model (workflow/rules/simultaneous.smk; README "Simultaneous
# three-body model"). Validated by cradle.config.simultaneous.check_config. Outcome sequences and
# St_c of both models traced on a log St grid (n_grid points over st_range), bisected to rtol.
simultaneous:
  study: simultaneous
  figure_cases: [hmu_cs_tk, lmu_cs_tn]
  st_range: [0.1, 1000]
  n_grid: 400
  rtol: 1.0e-6
  st_max_figure: 20
  work_precision:
    case: hmu_cs_tk
    stokes: [1.0, 3.0, 4.2, 6.0, 15.0]
    methods: [compiled_radau, LSODA, Radau, BDF, RK45]
    rtols: [1.0e-4, 1.0e-6, 1.0e-8, 1.0e-10]

# ---- Speed against accuracy (workflow/rules/work_precision.smk; README "Performance" and
# "Which method to trust when"). The closed form (reference) against the time integrators
# (solve_ivp methods and compiled_dopri5, the compiled Dormand-Prince 5(4)) over rtol; two-body
# collisions of both films at stokes_factors x each pair's St_c, and the three-body series
# at points named relative to the case's St_c (below, near_low, between, near_high, above).
# Validated by cradle.config.work_precision.studies_from_config. Outputs results/<name>.nc and
# results/figures/<name>.png/.pdf; `snakemake -c2 <name>` builds one.
work_precision:
  work_precision:            # default target, ~30 s on 2 cores
    default: true
    cases: [lmu_cs_tn, hmu_cs_tk]
    model: current
    p_gt_Pa: 5.5e+8
    stokes_factors: [0.3, 0.999, 1.001, 3.0]
    three_body_cases: [lmu_cs_tn]
    three_body_stokes: [below, between, above]
    methods: [RK45, RK23, DOP853, Radau, BDF, LSODA, compiled_dopri5]
    optional_methods: [cvode_bdf, cvode_adams, numbalsoda_lsoda]   # where installed (extra peers)
    rtols: [1.0e-3, 1.0e-5, 1.0e-8]
    # each timing: runs repeated until the relative standard error of their mean is <= timing_precision,
    # at least timing_min_runs, at most repeats, no more than the minimum once they have used budget_s;
    # a point whose first run alone used budget_s is timed once, its precision undecided (as in the
    # simultaneous chart): the second run of each slow point was about a sixth of this job's CPU
    timing_precision: 0.05
    timing_min_runs: 1
    repeats: 5
    budget_s: 0.2
  work_precision_full:       # not a default target (several minutes): every tolerance
    default: false
    cases: [lmu_cs_tn, hmu_cs_tk]
    model: current
    p_gt_Pa: 5.5e+8
    stokes_factors: [0.1, 0.9, 0.999, 1.001, 1.1, 10.0]
    three_body_cases: [lmu_cs_tn, hmu_cs_tk]
    three_body_stokes: [below, near_low, between, near_high, above]
    methods: [RK45, RK23, DOP853, Radau, BDF, LSODA, compiled_dopri5]
    optional_methods: [cvode_bdf, cvode_adams, numbalsoda_lsoda]
    rtols: [1.0e-3, 1.0e-4, 1.0e-5, 1.0e-6, 1.0e-7, 1.0e-8, 1.0e-9, 1.0e-10, 1.0e-11, 1.0e-12]
    repeats: 5

# ---- Regime maps at scale (workflow/rules/regime_maps.smk; cradle.analysis.regime). Every point of
# the St x p_gt grid is a closed-form series evaluation (1e6 points: about a second on 2 cores); the
# traced St_c,1-2 and St_c,2-3 (rtol 1e-8, trace_rows p_gt rows) are drawn on the map.
# Axes are log-spaced {min, max, count}. Not a default target: `snakemake -c2 regime_map_lmu_cs_tn`.
regime_maps:
  regime_map_lmu_cs_tn:
    description: Figure 9 plane at 1000 x 1000 points, lmu_cs_tn, current model
    default: false
    case: lmu_cs_tn
    model: current
    stokes: {st_range: [0.1, 100], count: 1000}
    p_gt_Pa: {min: 1.0e+8, max: 1.0e+9, count: 1000}
    trace_rows: 200

# ---- Model ehd-pv on the Table 2 cases (workflow/rules/piezoviscous.smk; docs/ehd_pv.md).
# Not a default target: `snakemake -c2 piezoviscous`. Each three-body value is one collision
# with both films resolved (0.1-0.7 s CPU), so the St grids are coarse: St_c are bisected to
# 1 %, a cell holding two changes is re-traced (cradle.analysis.transitions), and above St 100
# every case is FS under every model here, so the traced range stops there. The alpha band
# repeats the traces at the ends of each oil's pressure_viscosity range (cradle/data/oils.yaml).
# Validated by cradle.config.piezoviscous.check_config before any job runs.
piezoviscous:
  cases: [hmu_cs_tk, hmu_cs_tn, hmu_ss_tk, hmu_ss_tn, lmu_cs_tk, lmu_cs_tn, lmu_ss_tk, lmu_ss_tn]
  law: barus
  st_range: [0.1, 100]
  n_grid: 16
  rtol: 0.01
  alpha_band: true
  alpha_band_n_grid: 8
  two_body_cases: [tb_hmu_ss, tb_lmu_cs]
  two_body_models: [ehd-pv, kd2006, current]
  two_body_stokes: {st_range: [0.5, 30], count: 16}
  three_body_cases: [hmu_cs_tk, lmu_cs_tn]
  three_body_stokes: {st_range: [0.5, 20], count: 16}
  # grid error: 24 / 48 / 96 radial cells; three-body St_c of these cases (every Table 2 case) bisected to
  # grid_error_rtol and the outcome at grid_error_points St of the experimental range per grid;
  # two-body e_w at grid_error_two_body_stokes and St_c (cradle.analysis.piezoviscous_grid)
  grid_error: true
  grid_error_cases: [hmu_cs_tk, hmu_cs_tn, hmu_ss_tk, hmu_ss_tn, lmu_cs_tk, lmu_cs_tn, lmu_ss_tk, lmu_ss_tn]
  grid_error_points: 5
  grid_error_rtol: 5.0e-4
  grid_error_two_body_stokes: [3.0, 10.0]
  # the inverse question for alpha: every case traced with Barus at these alpha (1/GPa; 0 is the
  # isoviscous three-body EHD model) and with Roelands at the oil's nominal alpha
  alpha_sweep: true
  alpha_sweep_per_GPa: [0, 5, 10, 15, 20, 30, 40]
  alpha_sweep_n_grid: 8
  alpha_sweep_roelands: true

# ---- Chains of N bodies (workflow/rules/chains.smk; docs/chains.md). Not a default target:
# `snakemake -c1 chains`. The series model on chains (closed form): cradle = chains of n like
# spheres with a three-body case's films (contact 1-2 the striker's film, every other contact the
# targets' bridged film); wall = a sphere on a wetted wall beside the same sphere on a like
# sphere; striker = a three-body case with the striker's radius scaled. St_c are bracketed on a
# log grid of n_grid points over st_range (searched beyond it up to 1e-8 ... 1e8) and refined to
# rtol. Validated by cradle.config.chains.check_config before any job runs.
chains:
  model: current
  p_gt_Pa: 5.5e+8
  st_range: [0.01, 1.0e+4]
  n_grid: 240
  rtol: 1.0e-8
  cradle:
    case: hmu_cs_tk
    n_bodies: [2, 3, 4, 5, 6, 7, 8]
  wall:
    case: wall_tb_hmu_ss
    beside: tb_hmu_ss
  striker:
    case: hmu_cs_tk
    radius_ratios: [0.5, 0.625, 0.75, 0.875, 1.0, 1.05, 1.1, 1.25, 1.5, 1.75, 2.0]
  simultaneous:  # the chains of `cradle` under a second model, all films at once
    case: hmu_cs_tk
    n_bodies: [2, 3, 4, 5, 6, 7, 8]
    model: simultaneous
