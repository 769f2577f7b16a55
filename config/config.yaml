# cradle workflow configuration: studies, and optional inline additions to the data files.
#
# Units: p_gt in Pa (absolute), velocity in m/s (striker impact speed v0), x_f23 in um.
# Validated before any job runs: workflow/schemas/config.schema.yaml (structure), then
# cradle.study.load_studies (physics, names, ranges). The README's "Workflow" section
# documents every key.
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

studies:
  # Table 2 of Donahue et al. (2010): every three-body case under the current model.
  # The grid spans 0.02-5 m/s so that every predicted transition of the literal model
  # (about 0.6-1.5 m/s) lies inside it. Outputs: results/table2.nc, .csv, .md.
  table2:
    description: Table 2, all eight three-body cases, current model, p_gt = 5.5e8 Pa
    cases: [hmu_cs_tk, hmu_cs_tn, hmu_ss_tk, hmu_ss_tn, lmu_cs_tk, lmu_cs_tn, lmu_ss_tk, lmu_ss_tn]
    models: [current]
    solver: closed_form
    p_gt: [5.5e+8]
    velocity: {min: 0.02, max: 5.0, count: 1200, spacing: log}
    velocity_blocks: 1
    table: true

# ---- Uncertainty of the regime map (workflow/rules/uncertainty.smk; README "Uncertainty of
# the regime map"). Each study: outcome sets over an input box, per case and St. Input keys
# carry their unit (x0_23_um, p_gt_Pa, viscosity_cP, ...); a range is {lower, upper},
# {relative}, {minus, plus} or a mix; lower: roughness approaches x_b. Validated by
# cradle.uncertainty.studies_from_config before any job runs.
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
