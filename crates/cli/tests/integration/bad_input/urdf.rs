//! Malformed URDFs: typed model errors from the library, and CLI failures naming the file and the culprit.

use super::*;

/// Each row's input turns the UR5 URDF into the bad one.
type UrdfRow = Bad<fn(&str) -> String, DynamicsError>;

const WRIST_3_INERTIAL: &str = r#"<inertial>
      <origin xyz="0 0 0.081141" rpy="0 0 0"/>
      <mass value="0.1879"/>
      <inertia ixx="9.434145833333333e-05" ixy="0" ixz="0" iyy="9.434145833333333e-05" iyz="0" izz="0.00015032"/>
    </inertial>"#;

const WRIST_2_INERTIAL: &str = r#"<inertial>
      <origin xyz="0 0.01634 0.09285" rpy="0 0 0"/>
      <mass value="1.219"/>
      <inertia ixx="0.0019504" ixy="0" ixz="0" iyy="0.0009752000000000001" iyz="0" izz="0.0019504"/>
    </inertial>"#;

const MESH_ONLY: &str = r#"<visual><geometry><mesh filename="package://ur5/wrist2.dae"/></geometry></visual>
    <collision><geometry><mesh filename="package://ur5/wrist2.stl"/></geometry></collision>"#;

fn urdf_rows() -> Vec<UrdfRow> {
    vec![
        Bad {
            name: "not XML",
            input: |_| "name: ur5\njoints: [shoulder_pan_joint]\n".to_owned(),
            variant: variant!(DynamicsError::MalformedUrdf { .. }),
            names: &["malformed URDF"],
        },
        Bad {
            name: "bad XML (unclosed tag)",
            input: |u| edit(u, r#"<link name="tool0"/>"#, r#"<link name="tool0">"#),
            variant: variant!(DynamicsError::MalformedUrdf { .. }),
            names: &["malformed URDF"],
        },
        Bad {
            name: "missing inertial",
            input: |u| edit(u, WRIST_3_INERTIAL, ""),
            variant: variant!(DynamicsError::MasslessBody { .. }),
            names: &["`wrist_3_link` has no mass"],
        },
        Bad {
            name: "mesh-only link",
            input: |u| edit(u, WRIST_2_INERTIAL, MESH_ONLY),
            variant: variant!(DynamicsError::MasslessBody { .. }),
            names: &["`wrist_2_link` has no mass"],
        },
        Bad {
            name: "zero mass",
            input: |u| edit(u, r#"<mass value="0.1879"/>"#, r#"<mass value="0"/>"#),
            variant: variant!(DynamicsError::NonPositiveMass { .. }),
            names: &["link `wrist_3_link`: mass 0 must be positive"],
        },
        Bad {
            name: "negative mass",
            input: |u| edit(u, r#"<mass value="8.393"/>"#, r#"<mass value="-8.393"/>"#),
            variant: variant!(DynamicsError::NonPositiveMass { .. }),
            names: &["link `upper_arm_link`: mass -8.393 must be positive"],
        },
        Bad {
            name: "non-positive-definite inertia",
            input: |u| edit(u, r#"ixx="0.0018640000000000002""#, r#"ixx="-0.002""#),
            variant: variant!(DynamicsError::InertiaNotPositiveDefinite { .. }),
            names: &["link `forearm_link`: inertia is not symmetric positive definite"],
        },
        Bad {
            name: "non-finite origin",
            input: |u| edit(u, r#"xyz="-0.425 0 0""#, r#"xyz="-0.425 nan 0""#),
            variant: variant!(DynamicsError::Argument(ArgumentError::NonFinite { .. })),
            names: &["joint `elbow_joint` origin[1] is not finite"],
        },
        Bad {
            name: "kinematic loop",
            input: |u| {
                edit(
                    u,
                    r#"<parent link="base_link"/>"#,
                    r#"<parent link="wrist_3_link"/>"#,
                )
            },
            variant: variant!(DynamicsError::KinematicLoop { .. }),
            names: &["kinematic loop through link `shoulder_link`"],
        },
        Bad {
            name: "missing parent",
            input: |u| {
                edit(
                    u,
                    r#"<parent link="upper_arm_link"/>"#,
                    r#"<parent link="arm"/>"#,
                )
            },
            variant: variant!(DynamicsError::MissingLink { .. }),
            names: &["joint `elbow_joint` refers to undefined parent link `arm`"],
        },
        Bad {
            name: "unknown joint type",
            input: |u| {
                edit(
                    u,
                    r#"name="wrist_1_joint" type="revolute""#,
                    r#"name="wrist_1_joint" type="hinge""#,
                )
            },
            variant: variant!(DynamicsError::UnsupportedJoint { .. }),
            names: &["joint `wrist_1_joint` has unsupported type `hinge`"],
        },
        Bad {
            name: "unsupported joint type",
            input: |u| {
                edit(
                    u,
                    r#"name="wrist_1_joint" type="revolute""#,
                    r#"name="wrist_1_joint" type="floating""#,
                )
            },
            variant: variant!(DynamicsError::UnsupportedJoint { .. }),
            names: &["joint `wrist_1_joint` has unsupported type `floating`"],
        },
    ]
}

#[test]
fn bad_urdfs_are_typed_model_errors() {
    let urdf = ur5_urdf();
    expect_rejections(&urdf_rows(), |bad| {
        Model::from_urdf_str(&bad(&urdf), TOOL_FRAME).map(|_| ())
    });
    let missing: Bad<PathBuf, DynamicsError> = Bad {
        name: "missing URDF file",
        input: PathBuf::from("/nonexistent/ur5.urdf"),
        variant: variant!(DynamicsError::Io { .. }),
        names: &["/nonexistent/ur5.urdf"],
    };
    expect_rejections(&[missing], |path| {
        Model::from_urdf_file(path, TOOL_FRAME).map(|_| ())
    });
}

/// An assets folder like the repository's, with `urdf` as its URDF.
pub(crate) fn assets_with_urdf(dir: &Path, urdf: &str) -> PathBuf {
    let assets = dir.join("assets");
    std::fs::create_dir_all(assets.join("ur5")).unwrap();
    std::fs::create_dir_all(assets.join("cases")).unwrap();
    std::fs::create_dir_all(assets.join("robots")).unwrap();
    std::fs::write(assets.join("ur5/ur5.urdf"), urdf).unwrap();
    std::fs::copy(
        assets_dir().join("robots/ur5.toml"),
        assets.join("robots/ur5.toml"),
    )
    .unwrap();
    for n in 1..=5 {
        let name = format!("cases/case{n}.toml");
        std::fs::copy(assets_dir().join(&name), assets.join(&name)).unwrap();
    }
    assets
}

#[test]
fn bad_urdfs_fail_the_cli_naming_the_file_and_the_culprit() {
    let urdf = ur5_urdf();
    let calls: Vec<BadCall> = urdf_rows()
        .iter()
        .enumerate()
        .map(|(i, row)| {
            let dir = scratch_dir(&format!("bad_input_urdf_{i}"));
            let assets = assets_with_urdf(&dir, &(row.input)(&urdf));
            let out = dir.join("results");
            let mut names: Vec<String> = row.names.iter().map(|s| (*s).to_owned()).collect();
            names.push(text(&assets.join("ur5/ur5.urdf")));
            BadCall {
                name: row.name,
                args: args(&[
                    "bench",
                    "--assets",
                    &text(&assets),
                    "--cases",
                    "1",
                    "--trajectories",
                    "1",
                    "--controllers",
                    "backstepping",
                    "--out",
                    &text(&out),
                ]),
                names,
                clean: Some(dir),
            }
        })
        .collect();
    expect_cli_rejections(&calls);
}
