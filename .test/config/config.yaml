# Small configuration for CI, in the Snakemake workflow catalog's `.test/` convention:
#
#   snakemake -c2 --directory .test            (outputs under .test/results/)
#
# Every rules file of the default run is exercised on coarse grids (about a minute on
# 2 cores): sweeps split over jobs (table2, simultaneous) and one-job studies, Table 2 and its extensions, Figures 5-12 with their
# data, the reproduction report, the uncertainty, calibration, simultaneous and work-precision
# studies.
# The numbers it gives are smoke-test numbers, not results: the default configuration is
# config/config.yaml.

# the data files of the repository (relative to the working directory .test/)
data_dir: ../config

studies:
  table2:
    description: Table 2 cases on a coarse grid, current model (CI)
    cases: [hmu_cs_tk, hmu_cs_tn, hmu_ss_tk, hmu_ss_tn, lmu_cs_tk, lmu_cs_tn, lmu_ss_tk, lmu_ss_tn]
    models: [current]
    solver: closed_form
    p_gt_Pa: [5.5e+8]
    velocity_m_s: {min: 0.02, max: 5.0, count: 150, spacing: log}
    velocity_blocks: 2
    table: true
  fig_threebody:
    description: three-body e_w figures on a coarse grid (CI)
    cases: [hmu_cs_tk, hmu_cs_tn, hmu_ss_tk, hmu_ss_tn, lmu_cs_tk, lmu_cs_tn, lmu_ss_tk, lmu_ss_tn]
    models: [current, no-bridge, drg2002]
    solver: closed_form
    p_gt_Pa: [5.5e+8]
    velocity_m_s: {min: 0.01, max: 5.5, count: 60, spacing: linear}
  fig07:
    description: two-body cases, modified DRG and current model (CI)
    cases: [tb_hmu_ss, tb_lmu_cs]
    models: [drg2002, current]
    solver: closed_form
    p_gt_Pa: [5.5e+8]
    velocity_m_s: {min: 0.005, max: 8.0, count: 60, spacing: linear}
  simultaneous:
    description: series against simultaneous three-body model, two cases (CI)
    cases: [hmu_cs_tk, lmu_cs_tn]
    models: [current, simultaneous]
    p_gt_Pa: [5.5e+8]
    velocity_m_s: {min: 0.1, max: 5.5, count: 12, spacing: linear}
    velocity_blocks: 2

figures:
  threebody_study: fig_threebody
  twobody_studies: [fig07]
  table_study: table2
  fig08_cases: [hmu_cs_tk, lmu_cs_tn]
  st_max_threebody: 20
  st_max_twobody: 30
  critical: {st_range: [0.05, 200], n_grid: 60, rtol: 1.0e-8}
  fig06:
    case: hmu_cs_tk
    model: current
    p_gt_Pa: 5.5e+8
    x_f23_um: {min: 10, max: 10000, count: 8}
    stokes: {st_range: [0.1, 100], n_grid: 40, rtol: 1.0e-6}
  fig09:
    case: lmu_cs_tn
    model: current
    p_gt_Pa: {min: 1.0e+8, max: 2.0e+9, count: 8}
    stokes: {st_range: [0.1, 100], n_grid: 40, rtol: 1.0e-6}

uncertainty:
  table2:
    description: Table 2 cases, x_0,2-3 and p_gt ranges on a coarse box (CI)
    model: current
    cases: [hmu_cs_tk, lmu_cs_tn]
    p_gt_Pa: 5.5e+8
    st_range: [0.2, 100]
    n_stokes: 40
    rtol: 1.0e-4
    inputs:
      x0_23_um: {lower: roughness, plus: 10, samples: 3}
      p_gt_Pa: {lower: 4.0e+8, upper: 7.0e+8, samples: 3}
    refine_levels: 1
    n_check: 4

calibration:
  model: current
  cases: [hmu_cs_tk, lmu_cs_tn]
  p_gt_Pa: {lower: 1.0e+8, upper: 1.0e+9, count: 9}
  x0_23_um: {plus: 10, step: 5.0}
  n_stokes: 8
  rtol: 1.0e-3

simultaneous:
  study: simultaneous
  figure_cases: [hmu_cs_tk, lmu_cs_tn]
  st_range: [0.5, 100]
  n_grid: 12
  rtol: 1.0e-3
  st_max_figure: 20
  work_precision:
    case: hmu_cs_tk
    stokes: [1.0, 6.0]
    methods: [LSODA, RK45]
    rtols: [1.0e-4, 1.0e-6]

work_precision:
  work_precision:
    default: true
    cases: [lmu_cs_tn]
    model: current
    p_gt_Pa: 5.5e+8
    stokes_factors: [0.3, 3.0]
    three_body_cases: [lmu_cs_tn]
    three_body_stokes: [below, above]
    methods: [RK45, Radau]
    rtols: [1.0e-3, 1.0e-6]
    repeats: 1
