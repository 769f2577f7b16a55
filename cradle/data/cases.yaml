# Collision cases. Table 2 of Donahue et al. (2010): three-body cases, and
# the two two-body cases of Figure 7 (caption's "mm" read as um, erratum 2).
# Film thicknesses in micrometres (key suffix _um), velocities in m/s.
# A three-body case gives either x_excess_23_um (as Table 2 does) or
# bridge_height_um (the bridge height h of eq 8, from which x_excess follows).
# Outcome sequences are in order of increasing impact velocity, as printed.
three_body:
  hmu_cs_tk:
    label: "hµ_cs_tk"
    material: chrome_steel_52100
    oil: silicone_12000cP
    x0_12_um: 412
    x0_23_um: 10
    x_excess_23_um: 1534
    velocity_range_m_s: [0.22, 0.65]
    experimental_outcomes: [FA, RNC, FS]
    paper_predicted_outcomes: [FA, RNC, FS]
  hmu_cs_tn:
    label: "hµ_cs_tn"
    material: chrome_steel_52100
    oil: silicone_12000cP
    x0_12_um: 310
    x0_23_um: 7
    x_excess_23_um: 1138
    velocity_range_m_s: [0.23, 0.83]
    experimental_outcomes: [FA, RNC, FS]
    paper_predicted_outcomes: [FA, RNC, FS]
  hmu_ss_tk:
    label: "hµ_ss_tk"
    material: stainless_steel_316
    oil: silicone_12000cP
    x0_12_um: 416
    x0_23_um: 10
    x_excess_23_um: 1577
    velocity_range_m_s: [0.11, 1.8]
    experimental_outcomes: [FA, RNC, FS]
    paper_predicted_outcomes: [FA, RNC, FS]
  hmu_ss_tn:
    label: "hµ_ss_tn"
    material: stainless_steel_316
    oil: silicone_12000cP
    x0_12_um: 313
    x0_23_um: 7
    x_excess_23_um: 1155
    velocity_range_m_s: [0.11, 0.84]
    experimental_outcomes: [FA, RNC, FS]
    paper_predicted_outcomes: [FA, RNC, FS]
  lmu_cs_tk:
    label: "lµ_cs_tk"
    material: chrome_steel_52100
    oil: silicone_5120cP
    x0_12_um: 280
    x0_23_um: 10
    x_excess_23_um: 1106
    velocity_range_m_s: [0.14, 0.55]
    experimental_outcomes: [FA, RNC, FS]
    paper_predicted_outcomes: [FA, NC, RNC, FS]
  lmu_cs_tn:
    label: "lµ_cs_tn"
    material: chrome_steel_52100
    oil: silicone_5120cP
    x0_12_um: 202
    x0_23_um: 10
    x_excess_23_um: 892
    velocity_range_m_s: [0.17, 0.87]
    experimental_outcomes: [FA, RNC, FS]
    paper_predicted_outcomes: [FA, NC, RNC, FS]
  lmu_ss_tk:
    label: "lµ_ss_tk"
    material: stainless_steel_316
    oil: silicone_5120cP
    x0_12_um: 295
    x0_23_um: 10
    x_excess_23_um: 1105
    velocity_range_m_s: [0.11, 0.40]
    experimental_outcomes: [FA, RNC, FS]
    paper_predicted_outcomes: [FA, NC, RNC, FS]
  lmu_ss_tn:
    label: "lµ_ss_tn"
    material: stainless_steel_316
    oil: silicone_5120cP
    x0_12_um: 219
    x0_23_um: 10
    x_excess_23_um: 890
    velocity_range_m_s: [0.19, 0.51]
    experimental_outcomes: [FA, RNC, FS]
    paper_predicted_outcomes: [FA, NC, RNC, FS]
two_body:
  tb_hmu_ss:
    label: "two-body, stainless steel, 12000 cP, 294 µm"
    material: stainless_steel_316
    oil: silicone_12000cP
    x0_um: 294
  tb_lmu_cs:
    label: "two-body, chrome steel, 5120 cP, 180 µm"
    material: chrome_steel_52100
    oil: silicone_5120cP
    x0_um: 180
# Chains: an ordered list of bodies (the striker first; a wall, if any, last) and one contact
# between each pair of neighbours (docs/chains.md). A body: material, radius_mm (default: the
# material's) or wall: true. A contact: between [a, b] (body names, default 1, 2, ...), its oil and
# layer x0_um, optionally the bridge (x_excess_um or bridge_height_um); or dry: true. e_d defaults
# to the material's for two bodies of one material and must be given (dry_restitution) otherwise.
chains:
  chain_hmu_cs_tk:
    label: "hµ_cs_tk as a chain of three"
    velocity_range_m_s: [0.22, 0.65]
    bodies:
      - {material: chrome_steel_52100}
      - {material: chrome_steel_52100}
      - {material: chrome_steel_52100}
    contacts:
      - {between: ["1", "2"], oil: silicone_12000cP, x0_um: 412}
      - {between: ["2", "3"], oil: silicone_12000cP, x0_um: 10, x_excess_um: 1534}
  cradle5_hmu_cs_tk:
    label: "five chrome-steel spheres, hµ_cs_tk's films (1-2 film, bridged target contacts)"
    bodies:
      - {material: chrome_steel_52100}
      - {material: chrome_steel_52100}
      - {material: chrome_steel_52100}
      - {material: chrome_steel_52100}
      - {material: chrome_steel_52100}
    contacts:
      - {between: ["1", "2"], oil: silicone_12000cP, x0_um: 412}
      - {between: ["2", "3"], oil: silicone_12000cP, x0_um: 10, x_excess_um: 1534}
      - {between: ["3", "4"], oil: silicone_12000cP, x0_um: 10, x_excess_um: 1534}
      - {between: ["4", "5"], oil: silicone_12000cP, x0_um: 10, x_excess_um: 1534}
  wall_tb_hmu_ss:
    label: "stainless-steel sphere on a wetted stainless-steel wall, 12000 cP, 294 µm"
    bodies:
      - {material: stainless_steel_316}
      - {material: stainless_steel_316, wall: true}
    contacts:
      - {between: ["1", "2"], oil: silicone_12000cP, x0_um: 294}
  striker_half_hmu_cs_tk:
    label: "hµ_cs_tk with a striker of half the targets' radius"
    bodies:
      - {material: chrome_steel_52100, radius_mm: 6.35}
      - {material: chrome_steel_52100}
      - {material: chrome_steel_52100}
    contacts:
      - {between: ["1", "2"], oil: silicone_12000cP, x0_um: 412}
      - {between: ["2", "3"], oil: silicone_12000cP, x0_um: 10, x_excess_um: 1534}
