//! The tool-point sampler (the paper's trajectories as tool points), re-checked by other means:
//! each end's tool origin by the UR5's DH kinematics (`trajectories.rs`, written from the
//! published table), the shell from the DH shoulder, whole paths at every control step against
//! the workspace margins or, on other arms, at 200 points against their limits
//! (`any_arm_sampler.rs`), the endpoints' distribution against the shell's uniform volume
//! distribution integrated here in closed form, and the solver's step against one built from a
//! finite-difference Jacobian of the DH kinematics.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use idlearn_controllers as controllers;

use crate::rng as seeded;
use controllers::trajectory::{PAPER_DURATION, PAPER_STEPS, ToolPointPath};
use controllers::{
    ControllerError, IkSettings, JointBox, LimitsCheck, PathLimits, PositionIk, ToolPointSampler,
    ToolPointSettings, ToolShell, WorkspaceMargins,
};
use dynamics::ArgumentError;
use nalgebra::{DMatrix, DVector, Vector3};

use crate::any_arm_sampler::assert_within;
use crate::robots::{robot, ur5};
use crate::trajectories::{assert_keeps_margins, dh_frames, origin, smallest_determinant};

/// The UR5's shoulder, DH frame 1's origin: `d1` above the base.
const SHOULDER: Vector3<f64> = Vector3::new(0.0, 0.0, 0.089159);
const WRIST_3: usize = 5;

fn dh_tool(q: &[f64]) -> Vector3<f64> {
    origin(&dh_frames(q)[6])
}

/// Whether `offset` from the shoulder lies in `shell`, written out from the shell's definition.
fn in_shell(shell: &ToolShell, offset: &Vector3<f64>) -> bool {
    let radius = (offset.x * offset.x + offset.y * offset.y + offset.z * offset.z).sqrt();
    let axis_distance = (offset.x * offset.x + offset.y * offset.y).sqrt();
    (shell.min_radius..=shell.max_radius).contains(&radius)
        && (shell.min_height..=shell.max_height).contains(&offset.z)
        && axis_distance >= shell.min_axis_distance
}

fn paper_sampler() -> ToolPointSampler {
    ToolPointSampler::paper(&ur5())
        .unwrap()
        .holding(&[WRIST_3])
        .unwrap()
}

/// The paths of trajectories `0..n` of case 0 under `master`.
fn sample_paths(sampler: &mut ToolPointSampler, master: u64, n: u64) -> Vec<ToolPointPath> {
    (0..n)
        .map(|i| sampler.sample_path(&mut seeded(master, &[0, i])).unwrap())
        .collect()
}

#[test]
fn every_end_solves_its_point_in_the_shell_with_wrist_3_at_home() {
    let model = ur5();
    let margins = WorkspaceMargins::default();
    let settings = ToolPointSettings::default();
    let joint_box = JointBox::default();
    let mut sampler = paper_sampler();
    assert_eq!(sampler.shoulder(), SHOULDER);
    let mut smallest_det = f64::INFINITY;
    for (i, sampled) in sample_paths(&mut sampler, 11, 24).iter().enumerate() {
        let path = &sampled.path;
        assert_eq!(
            (path.duration(), path.steps()),
            (PAPER_DURATION, PAPER_STEPS)
        );
        for (q, point) in [
            (path.start(), sampled.start_point),
            (path.target(), sampled.target_point),
        ] {
            let miss = (dh_tool(q) - point).norm();
            assert!(
                miss <= settings.ik.tolerance,
                "path {i}: tool {miss:e} m from its point"
            );
            assert!(
                in_shell(&settings.shell, &(point - SHOULDER)),
                "path {i}: {point:?}"
            );
            assert_eq!(q[WRIST_3], settings.home[WRIST_3], "path {i}");
            for (j, qj) in q.iter().enumerate() {
                assert!(
                    (joint_box.lower[j]..=joint_box.upper[j]).contains(qj),
                    "path {i}: joint {j} at {qj}"
                );
            }
        }
        let label = format!("path {i}");
        smallest_det = smallest_det.min(assert_keeps_margins(&model, path, &margins, &label));
    }
    assert!(smallest_det >= smallest_determinant(&margins) * (1.0 - 1e-9));
}

#[test]
fn wrist_3_stays_at_home_unheld_as_the_tool_lies_on_its_axis() {
    // The UR5's tool origin is on the axis of wrist 3 (DH frame 6 is d6 along z5), so the
    // position Jacobian's last column is zero and position-only steps never turn it: the
    // paper's "acceleration values of sixth joints ... mostly zero" (§IV-C) without holding it.
    let home = ToolPointSettings::default().home;
    let frames = dh_frames(&home);
    let on_axis =
        (origin(&frames[6]) - origin(&frames[5])).cross(&frames[5].fixed_view::<3, 1>(0, 2));
    assert!(on_axis.norm() < 1e-15);
    let mut free = ToolPointSampler::paper(&ur5()).unwrap();
    for i in 0..20 {
        let path = free.sample(&mut seeded(12, &[0, i])).unwrap();
        for q in [path.start(), path.target()] {
            assert!(
                (q[WRIST_3] - home[WRIST_3]).abs() < 1e-12,
                "path {i}: {q:?}"
            );
        }
    }
}

#[test]
fn tool_points_of_other_arms_pass_their_limits_check() {
    // the UR10 is the UR5 scaled by about 1.4 (1.3 m reach); the Panda keeps the UR5's shell
    // (0.855 m reach) about its higher shoulder, from Franka's "ready" pose
    let ur10_shell = ToolShell {
        min_radius: 0.5,
        max_radius: 1.0,
        min_height: 0.15,
        max_height: 0.85,
        min_axis_distance: 0.35,
    };
    let arms = [
        ("ur10", ToolPointSettings::default().home, ur10_shell, 5),
        (
            "panda",
            vec![0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785],
            ToolShell::default(),
            6,
        ),
    ];
    for (name, home, shell, held) in arms {
        let model = robot(name);
        let settings = ToolPointSettings {
            home: home.clone(),
            shell: shell.clone(),
            ..ToolPointSettings::default()
        };
        let mut sampler = ToolPointSampler::new(
            LimitsCheck::new(&model, PathLimits::default()).unwrap(),
            JointBox::of_limits(&model),
            settings.clone(),
            PAPER_DURATION,
            PAPER_STEPS,
        )
        .unwrap()
        .holding(&[held])
        .unwrap();
        let mut data = dynamics::Data::new(&model);
        // the shoulder by forward kinematics of the home posture: joint 2's origin
        dynamics::forward_kinematics(&model, &mut data, &home).unwrap();
        let shoulder = data.world_from_body[1].translation.vector;
        for i in 0..8 {
            let sampled = sampler.sample_path(&mut seeded(2, &[0, i])).unwrap();
            for (q, point) in [
                (sampled.path.start(), sampled.start_point),
                (sampled.path.target(), sampled.target_point),
            ] {
                dynamics::forward_kinematics(&model, &mut data, q).unwrap();
                let miss = (data.world_from_tool.translation.vector - point).norm();
                assert!(miss <= settings.ik.tolerance, "{name} {i}: {miss:e} m");
                assert!(in_shell(&shell, &(point - shoulder)), "{name} {i}");
                assert_eq!(q[held], home[held], "{name} {i}");
            }
            assert_within(&model, &sampled.path, &PathLimits::default(), 200);
        }
    }
}

/// `∫ f` over `[a, b]` by Simpson's rule on `n` (even) intervals.
fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
    let h = (b - a) / n as f64;
    let inner: f64 = (1..n)
        .map(|i| f(a + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 })
        .sum();
    (f(a) + f(b) + inner) * h / 3.0
}

/// The largest gap between the empirical CDF of `samples` and `cdf` (the Kolmogorov–Smirnov
/// statistic).
fn ks_statistic(samples: &mut [f64], cdf: impl Fn(f64) -> f64) -> f64 {
    samples.sort_by(f64::total_cmp);
    let n = samples.len() as f64;
    samples
        .iter()
        .enumerate()
        .map(|(i, &x)| {
            let f = cdf(x);
            (f - i as f64 / n).abs().max((f - (i + 1) as f64 / n).abs())
        })
        .fold(0.0, f64::max)
}

#[test]
fn the_endpoints_fill_the_shell_uniformly() {
    // Uniform in the shell's volume, its marginals have closed-form densities: on the sphere
    // of radius ρ the height is uniform on [−ρ, ρ] (Archimedes), and the point is in the shell
    // where h is in the slab and h² ≤ ρ² − a², so the density of ρ is ∝ ρ² · L(ρ) / (2ρ), with
    // L the length of that set of heights; the horizontal section at height h is the annulus
    // between radii max(√(r_min² − h²), a) and √(r_max² − h²), so the density of h is ∝ its
    // area. Both CDFs are integrated here; the azimuth is uniform by symmetry.
    let shell = ToolShell::default();
    let (r_min, r_max, a) = (shell.min_radius, shell.max_radius, shell.min_axis_distance);
    let length_of_heights = |rho: f64| {
        let top = shell.max_height.min((rho * rho - a * a).max(0.0).sqrt());
        (top - shell.min_height).max(0.0)
    };
    let rho_density = |rho: f64| rho * length_of_heights(rho);
    let annulus = |h: f64| {
        let outer = r_max * r_max - h * h;
        let inner = (r_min * r_min - h * h).max(a * a);
        (outer - inner).max(0.0)
    };
    let grid = 2000;
    let rho_total = simpson(rho_density, r_min, r_max, grid);
    let h_total = simpson(annulus, shell.min_height, shell.max_height, grid);
    let rho_cdf = |x: f64| simpson(rho_density, r_min, x, 200) / rho_total;
    let h_cdf = |x: f64| simpson(annulus, shell.min_height, x, 200) / h_total;

    let mut sampler = paper_sampler();
    let paths = sample_paths(&mut sampler, 0, 1000);
    let offsets: Vec<Vector3<f64>> = paths
        .iter()
        .flat_map(|p| [p.start_point - SHOULDER, p.target_point - SHOULDER])
        .collect();
    let n = offsets.len() as f64;
    // the Kolmogorov–Smirnov critical value at a 0.1 % level, 1.95/√n
    let critical = 1.95 / n.sqrt();
    let mut rho: Vec<f64> = offsets.iter().map(|o| o.norm()).collect();
    let mut h: Vec<f64> = offsets.iter().map(|o| o.z).collect();
    let mut azimuth: Vec<f64> = offsets.iter().map(|o| o.y.atan2(o.x)).collect();
    let pi = std::f64::consts::PI;
    for (what, d) in [
        ("radius", ks_statistic(&mut rho, rho_cdf)),
        ("height", ks_statistic(&mut h, h_cdf)),
        (
            "azimuth",
            ks_statistic(&mut azimuth, |x| (x + pi) / (2.0 * pi)),
        ),
    ] {
        assert!(d < critical, "{what}: KS distance {d:.4} >= {critical:.4}");
    }
    // and the draws reach the shell's bounds: the extreme quantiles lie within a few
    // expected spacings of them
    let near = 10.0 / n;
    assert!(rho_cdf(rho[0]) < near && rho_cdf(rho[rho.len() - 1]) > 1.0 - near);
    assert!(h_cdf(h[0]) < near && h_cdf(h[h.len() - 1]) > 1.0 - near);
}

#[test]
fn same_seed_same_quintic_other_seed_other_quintic() {
    let mut sampler = paper_sampler();
    let mut draw = |master: u64, index: u64| {
        sampler
            .sample_path(&mut seeded(master, &[1, index]))
            .unwrap()
    };
    let a = draw(5, 0);
    let c = draw(6, 0);
    let b = draw(5, 0);
    let d = draw(5, 1);
    assert_eq!(a, b);
    assert_ne!(a.path, c.path);
    assert_ne!(a.path, d.path);
    // a fresh sampler gives the same path too
    let fresh = paper_sampler().sample(&mut seeded(5, &[1, 0])).unwrap();
    assert_eq!(fresh, a.path);
}

#[test]
fn a_point_out_of_reach_is_redrawn_and_a_shell_past_the_arm_refused() {
    let model = ur5();
    let mut sampler = paper_sampler();
    // the UR5 stretched out reaches about 1.0 m from its shoulder (0.81725 m of upper arm
    // and forearm, then the wrist's 0.09465 m and 0.0823 m, beside the 0.10915 m offset)
    let far = SHOULDER + Vector3::new(0.8, 0.3, 0.6);
    assert!((far - SHOULDER).norm() > 1.04);
    assert_eq!(sampler.solve(&far).unwrap(), None);
    let mut ik = PositionIk::new(&model, IkSettings::default(), &[WRIST_3]).unwrap();
    assert_eq!(
        ik.solve(&ToolPointSettings::default().home, &far).unwrap(),
        None
    );
    // a shell reaching past the chain's length (1.1034 m from the shoulder) is refused
    let with_shell = |shell: ToolShell| {
        ToolPointSampler::new(
            LimitsCheck::new(&model, PathLimits::default()).unwrap(),
            JointBox::default(),
            ToolPointSettings {
                shell,
                ..ToolPointSettings::default()
            },
            PAPER_DURATION,
            PAPER_STEPS,
        )
    };
    let shell = |min_radius: f64, max_radius: f64| ToolShell {
        min_radius,
        max_radius,
        ..ToolShell::default()
    };
    assert!(matches!(
        with_shell(shell(0.5, 1.11)),
        Err(ControllerError::InvalidParameter {
            what: "shell.max_radius",
            ..
        })
    ));
    // a shell reaching past the arm's reach but not its chain's length is sampled, the points
    // out of reach drawn again: every end still solves its point
    let mut partly = with_shell(shell(0.5, 1.1)).unwrap();
    let mut beyond = 0;
    for i in 0..40 {
        let sampled = partly.sample_path(&mut seeded(4, &[0, i])).unwrap();
        for (q, point) in [
            (sampled.path.start(), sampled.start_point),
            (sampled.path.target(), sampled.target_point),
        ] {
            assert!((dh_tool(q) - point).norm() <= IkSettings::default().tolerance);
            beyond += usize::from((point - SHOULDER).norm() > 0.9);
        }
    }
    assert!(beyond > 0, "no end past 0.9 m");
}

#[test]
fn bad_settings_are_refused_by_name() {
    let model = ur5();
    let build = |settings: ToolPointSettings, joint_box: JointBox| {
        ToolPointSampler::new(
            LimitsCheck::new(&model, PathLimits::default()).unwrap(),
            joint_box,
            settings,
            PAPER_DURATION,
            PAPER_STEPS,
        )
        .map(|_| ())
    };
    let with = |f: fn(&mut ToolPointSettings)| {
        let mut s = ToolPointSettings::default();
        f(&mut s);
        s
    };
    build(ToolPointSettings::default(), JointBox::default()).unwrap();
    for (name, settings) in [
        ("shell.min_radius", with(|s| s.shell.min_radius = 0.7)),
        ("shell.min_radius", with(|s| s.shell.min_radius = -0.1)),
        ("shell.max_radius", with(|s| s.shell.max_radius = f64::NAN)),
        ("shell.min_height", with(|s| s.shell.min_height = 0.6)),
        (
            "shell.min_axis_distance",
            with(|s| s.shell.min_axis_distance = -0.1),
        ),
        // 0.69 from the axis at 0.1 above the shoulder is 0.697 from it: just inside 0.7
        // passes (below); 0.7 from the axis is outside every point of the sphere
        (
            "shell.min_axis_distance",
            with(|s| s.shell.min_axis_distance = 0.7),
        ),
        ("ik.damping", with(|s| s.ik.damping = 0.0)),
        ("ik.max_step", with(|s| s.ik.max_step = f64::INFINITY)),
        ("ik.tolerance", with(|s| s.ik.tolerance = -1e-6)),
        ("ik.max_iterations", with(|s| s.ik.max_iterations = 0)),
        // the shoulder lift of the default box is at most 0
        ("home", with(|s| s.home[1] = 0.1)),
    ] {
        let result = build(settings, JointBox::default());
        assert!(
            matches!(result, Err(ControllerError::InvalidParameter { what, .. }) if what == name),
            "{name}: {result:?}"
        );
    }
    build(
        with(|s| s.shell.min_axis_distance = 0.69),
        JointBox::default(),
    )
    .unwrap();
    assert!(matches!(
        build(with(|s| s.home.truncate(5)), JointBox::default()),
        Err(ControllerError::Argument(ArgumentError::SizeMismatch { what, .. })) if what == "home"
    ));
    assert!(matches!(
        build(with(|s| s.home[2] = f64::NAN), JointBox::default()),
        Err(ControllerError::Argument(ArgumentError::NonFinite {
            what,
            index: 2
        })) if what == "home"
    ));
    assert!(matches!(
        paper_sampler().holding(&[6]),
        Err(ControllerError::InvalidParameter {
            what: "hold_joints",
            ..
        })
    ));
    // a robot file's table is checked field by field
    let parsed: ToolPointSettings =
        toml::from_str("home = [0.0, -1.5, 1.8, -1.9, -1.5, 0.0]\nshell = { max_radius = 0.65 }")
            .unwrap();
    assert_eq!(parsed.shell.max_radius, 0.65);
    assert_eq!(parsed.shell.min_radius, ToolShell::default().min_radius);
    assert_eq!(parsed.ik, IkSettings::default());
    assert!(toml::from_str::<ToolPointSettings>("shell = { max_reach = 0.65 }").is_err());
}

#[test]
fn ik_from_home_converges_on_nearby_points_in_few_steps() {
    // Near home the step is a Newton step that leaves the fraction λ²/(σ² + λ²) of the error
    // along each singular direction of J: with the home posture's smallest singular value σ
    // the error shrinks by about that factor per step (the linearisation's second-order term
    // adds one step at most on a 2 cm move), so it takes k steps with 0.02·rateᵏ ≤ tolerance.
    let home = ToolPointSettings::default().home;
    let settings = IkSettings::default();
    let mut ik = PositionIk::new(&ur5(), settings.clone(), &[WRIST_3]).unwrap();
    let jacobian = dh_jacobian(&home, &[0, 1, 2, 3, 4]);
    let sigma = jacobian.clone().svd(false, false).singular_values.min();
    let lambda_sq = settings.damping * settings.damping;
    let rate = lambda_sq / (sigma * sigma + lambda_sq);
    assert!(rate < 0.05, "σ_min at home {sigma}");
    let distance = 0.02;
    let predicted = ((settings.tolerance / distance).ln() / rate.ln()).ceil() as usize;
    let at_home = dh_tool(&home);
    let mut rng = seeded(9, &[]);
    for _ in 0..20 {
        let direction = Vector3::from_fn(|_, _| rand::Rng::random_range(&mut rng, -1.0..1.0));
        let point = at_home + direction.normalize() * distance;
        let solution = ik.solve(&home, &point).unwrap().unwrap();
        assert!(solution.residual <= settings.tolerance);
        assert!((dh_tool(&solution.q) - point).norm() <= settings.tolerance);
        assert!(
            solution.iterations <= predicted + 1,
            "{} steps to {point:?}, {predicted} predicted",
            solution.iterations
        );
        assert_eq!(solution.q[WRIST_3], home[WRIST_3]);
    }
    // home itself takes no step
    let solution = ik.solve(&home, &at_home).unwrap().unwrap();
    assert_eq!((solution.iterations, solution.q), (0, home));
}

/// The position Jacobian of the DH tool origin over `joints`, by central differences.
fn dh_jacobian(q: &[f64], joints: &[usize]) -> DMatrix<f64> {
    let h = 1e-6;
    let mut jacobian = DMatrix::zeros(3, joints.len());
    for (column, &j) in joints.iter().enumerate() {
        let (mut plus, mut minus) = (q.to_vec(), q.to_vec());
        plus[j] += h;
        minus[j] -= h;
        let derivative = (dh_tool(&plus) - dh_tool(&minus)) / (2.0 * h);
        jacobian.column_mut(column).copy_from(&derivative);
    }
    jacobian
}

#[test]
fn the_step_is_damped_least_squares_on_a_finite_difference_jacobian() {
    let settings = IkSettings::default();
    let mut ik = PositionIk::new(&ur5(), settings.clone(), &[WRIST_3]).unwrap();
    let free = [0, 1, 2, 3, 4];
    let lambda_sq = settings.damping * settings.damping;
    let mut rng = seeded(10, &[]);
    let mut dq = [0.0; 6];
    let mut clamped = 0;
    for _ in 0..30 {
        let q: Vec<f64> = (0..6)
            .map(|_| rand::Rng::random_range(&mut rng, -3.0..3.0))
            .collect();
        // errors both shorter and longer than the step bound
        let length = rand::Rng::random_range(&mut rng, 0.01..0.3);
        let direction = Vector3::from_fn(|_, _| rand::Rng::random_range(&mut rng, -1.0..1.0));
        let point = dh_tool(&q) + direction.normalize() * length;
        let distance = ik.step(&q, &point, &mut dq).unwrap();
        assert!((distance - length).abs() < 1e-12);
        // the reference: Δq = Jᵀ (J Jᵀ + λ² I)⁻¹ e, e clamped to max_step
        let e = (point - dh_tool(&q)) * (settings.max_step / length).min(1.0);
        clamped += usize::from(length > settings.max_step);
        let jacobian = dh_jacobian(&q, &free);
        let gram = &jacobian * jacobian.transpose() + DMatrix::identity(3, 3) * lambda_sq;
        let reference = jacobian.transpose()
            * gram
                .lu()
                .solve(&DVector::from_column_slice(e.as_slice()))
                .unwrap();
        for (k, &j) in free.iter().enumerate() {
            assert!(
                (dq[j] - reference[k]).abs() < 1e-7 * reference.amax().max(1.0),
                "joint {j}: {} vs {}",
                dq[j],
                reference[k]
            );
        }
        assert_eq!(dq[WRIST_3], 0.0);
    }
    assert!(clamped > 5 && clamped < 25, "{clamped} of 30 clamped");
    let home = ToolPointSettings::default().home;
    let nan = Vector3::new(0.3, f64::NAN, 0.2);
    assert!(matches!(
        ik.step(&home, &nan, &mut dq),
        Err(ControllerError::Argument(ArgumentError::NonFinite {
            what,
            index: 1
        })) if what == "point"
    ));
    assert!(matches!(
        ik.step(&home, &Vector3::zeros(), &mut [0.0; 5]),
        Err(ControllerError::Argument(ArgumentError::SizeMismatch { what, .. })) if what == "dq"
    ));
}

#[test]
fn a_solution_outside_the_joint_box_is_redrawn() {
    // the base turned at most 1.5 rad either way: a point behind the arm (the home tool point
    // turned by π about the base axis) solves in the default box and is refused in this one
    let model = ur5();
    let mut narrow = JointBox::default();
    (narrow.lower[0], narrow.upper[0]) = (-1.5, 1.5);
    let mut sampler = ToolPointSampler::new(
        controllers::WorkspaceCheck::new(&model, WorkspaceMargins::default()).unwrap(),
        narrow.clone(),
        ToolPointSettings::default(),
        PAPER_DURATION,
        PAPER_STEPS,
    )
    .unwrap()
    .holding(&[WRIST_3])
    .unwrap();
    let home_offset = dh_tool(&ToolPointSettings::default().home) - SHOULDER;
    let behind = SHOULDER + Vector3::new(-home_offset.x, -home_offset.y, home_offset.z);
    assert!(paper_sampler().solve(&behind).unwrap().is_some());
    assert_eq!(sampler.solve(&behind).unwrap(), None);
    for i in 0..20 {
        let path = sampler.sample(&mut seeded(8, &[0, i])).unwrap();
        for q in [path.start(), path.target()] {
            assert!((-1.5..=1.5).contains(&q[0]), "path {i}: base at {}", q[0]);
        }
    }
}
