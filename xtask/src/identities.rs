//! `cargo xtask identities`: the course's identity table and worked examples.
//!
//! The same catalogue and generators as `tests/identities.rs`, with as many cases as asked and
//! a fixed seed (so two runs print the same table), reporting for each identity whether it
//! behaves as the course says and the worst error found, in ulps of the bound's scale and in
//! absolute terms.

use anyhow::{Context, Result};
use infographe_math::arbitrary;
use infographe_math::identities::{Claim, catalogue};
use infographe_math::transform::Transform;
use proptest::strategy::{Strategy, ValueTree};
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

/// Prints the table, then the worked examples; fails if any identity disagrees with the course.
pub fn run(cases: u32) -> Result<()> {
    anyhow::ensure!(cases > 0, "--cases must be at least 1");
    println!("The course's identities, {cases} cases each (degeneracy-biased, fixed seed)\n");
    println!(
        "{:<38} {:<7} {:<16} {:>8} {:>11} {:>7} {:>11}  course",
        "identity", "course", "here", "cases", "worst ulps", "bound", "worst abs"
    );
    let mut disagreements = 0;
    for identity in catalogue() {
        let seed = [7u8; 32];
        let mut runner = TestRunner::new_with_rng(
            Config {
                cases,
                ..Config::default()
            },
            TestRng::from_seed(RngAlgorithm::ChaCha, &seed),
        );
        let strategy = arbitrary::params(identity);
        let (mut worst_ulps, mut worst_abs, mut agree, mut min_ulps) =
            (0.0f64, 0.0f64, 0u32, f64::INFINITY);
        let mut bound = 0.0f64;
        for _ in 0..cases {
            let tree = strategy
                .new_tree(&mut runner)
                .map_err(|e| anyhow::anyhow!("{}: generator failed: {e}", identity.name))?;
            let e = identity.evaluate(&tree.current());
            worst_ulps = worst_ulps.max(e.ulps);
            min_ulps = min_ulps.min(e.ulps);
            worst_abs = worst_abs.max(e.abs_error);
            bound = bound.max(e.bound_ulps);
            agree += u32::from(e.agrees_with(identity.claim));
        }
        let course = match identity.claim {
            Claim::Holds => "=",
            Claim::Fails => "≠",
        };
        let here = match (identity.claim, agree == cases) {
            (Claim::Holds, true) => "holds".to_string(),
            (Claim::Fails, true) => "fails (as said)".to_string(),
            (_, false) => format!("DISAGREES {}×", cases - agree),
        };
        disagreements += cases - agree;
        // For "≠" the interesting number is how far the sides are at the *least* different
        // case (it must stay far beyond rounding); for "=" it is the worst rounding error.
        let ulps = if identity.claim == Claim::Fails {
            min_ulps
        } else {
            worst_ulps
        };
        println!(
            "{:<38} {:<7} {:<16} {:>8} {:>11.3e} {:>7.1} {:>11.3e}  {}",
            identity.name, course, here, cases, ulps, bound, worst_abs, identity.course
        );
    }
    println!(
        "\nulps: |lhs − rhs| per entry in units of ε·(magnitude of the entry's computation); bound: γ(k)/ε for the k roundings counted.\nFor \"≠\" rows the ulps column is the smallest difference found: it must stay ≫ the bound (> 1000×).\n"
    );
    worked_examples()?;
    anyhow::ensure!(
        disagreements == 0,
        "{disagreements} case(s) disagree with the course"
    );
    Ok(())
}

fn parse(s: &str) -> Result<Transform> {
    s.parse::<Transform>()
        .with_context(|| format!("parsing {s}"))
}

fn show_matrix(label: &str, t: &Transform) {
    let m = t.to_dmat4();
    println!("{label} =");
    for r in 0..4 {
        let row = m.row(r);
        // Entries below the printed precision print as 0 without a sign (a rounding residue
        // of −1e-16 would otherwise show as "-0.00000").
        let r =
            glam::DVec4::from_array(row.to_array().map(|x| if x.abs() < 5e-6 { 0.0 } else { x }));
        println!("    [{:>9.5} {:>9.5} {:>9.5} {:>9.5}]", r.x, r.y, r.z, r.w);
    }
}

/// The course's worked examples, evaluated by the library.
fn worked_examples() -> Result<()> {
    println!("Worked examples (LES TRANSFORMATIONS INVERSES, COMPOSÉES, AUTOUR D'UN POINT)\n");
    let m = parse("Tr(1,2,3)·Rot(45,0,0,1)·Scale(2,2,2)")?;
    let inv = m.inverse()?;
    println!("M   = {m}");
    println!("M⁻¹ = {inv}");
    show_matrix("M·M⁻¹", &(m.clone() * inv.clone()));

    println!();
    let rs = parse("Rot(30,0,0,1)·Scale(2,1,1)")?;
    let sr = parse("Scale(2,1,1)·Rot(30,0,0,1)")?;
    show_matrix(&format!("{rs}   (basis orthogonal)"), &rs);
    show_matrix(&format!("{sr}   (basis NOT orthogonal)"), &sr);
    let c = parse("Scale(2,1,1)")?.commutes_with(&parse("Rot(30,0,0,1)")?);
    println!(
        "Scale(2,1,1) and Rot(30,0,0,1) commute? {}: {}",
        c.commutes, c.reason
    );

    println!();
    let fixed = parse("Trans(2,3,0)Rot(z,-90)")?;
    let local = parse("Rot(z,-90)Trans(-3,2,0)")?;
    println!("fixed frame, read right to left: P_W = {fixed}");
    println!("local frame, read left to right: P_W = {local}");
    println!(
        "same transform: {}",
        fixed.to_dmat4().abs_diff_eq(local.to_dmat4(), 1e-15)
    );

    println!();
    let about = Transform::rot_about(
        glam::DVec3::new(1.0, 2.0, 0.0),
        90.0,
        glam::DVec3::new(0.0, 0.0, 1.0),
    )?;
    println!("rotation by 90° about p = (1,2): {about}");
    show_matrix(" ", &about);
    println!(
        "  (the slide's second translation entry p_y(1−cos θ) + p_x sin θ would give 3; the derivation gives 1)"
    );

    println!();
    for (a, b) in [
        ("Tr(1,2,3)", "Scale(2,3,4)"),
        ("Rot(30,0,0,1)", "Rot(40,0,1,0)"),
        ("Scale(2,2,2)", "Rot(40,0,0,1)"),
        ("Rot(180,0,0,1)", "Rot(180,1,0,0)"),
    ] {
        let c = parse(a)?.commutes_with(&parse(b)?);
        println!(
            "{a} · {b} {} {b} · {a}: {}",
            if c.commutes { "=" } else { "≠" },
            c.reason
        );
    }
    frames_and_invariants()
}

/// The coordinate-system, homogeneous and invariants slides.
fn frames_and_invariants() -> Result<()> {
    use glam::{DMat3, DVec2};
    use infographe_math::{frame, homogeneous, invariants};

    println!(
        "\nLES SYSTÈMES DE COORDONNÉES: the same point P in the three frames (P = O + x·i + y·j)"
    );
    let frames = frame::course_frames();
    let local = [
        DVec2::new(3.0, -1.0),
        DVec2::new(-1.5, 2.0),
        DVec2::new(1.0, 2.0),
    ];
    for (k, f) in frames.iter().enumerate() {
        let world = f.to_world(local[k]);
        println!(
            "  F{}: O = ({}, {}), i = ({}, {}), j = ({}, {});  P = ({}, {})  →  world ({}, {})",
            k + 1,
            f.origin().x,
            f.origin().y,
            f.i().x,
            f.i().y,
            f.j().x,
            f.j().y,
            local[k].x,
            local[k].y,
            world.x,
            world.y
        );
    }
    println!(
        "  (the slide's picture is not in the text: these frames are the library's choice, consistent with its numbers)"
    );

    println!("\nQue font ces transformations affines 2D?");
    for rows in [
        [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]],
        [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 0.5]],
    ] {
        let m = DMat3::from_cols_array_2d(&rows).transpose();
        let d = homogeneous::describe_2d(m).context("describing a course matrix")?;
        println!("  {:?}: {d}", rows);
    }

    println!("\nPENSER: what each transformation preserves");
    let cases = [
        ("changement d'échelle Scale(2,1,1)", "Scale(2,1,1)"),
        ("changement d'échelle uniforme Scale(2,2,2)", "Scale(2,2,2)"),
        ("rotation Rot(30,0,0,1)", "Rot(30,0,0,1)"),
        ("translation Tr(1,2,3)", "Tr(1,2,3)"),
        ("cisaillement Shear(1,0,0,0,0,0)", "Shear(1,0,0,0,0,0)"),
    ];
    let mut table = invariants::InvariantsTable { rows: Vec::new() };
    for (name, t) in cases {
        let inv = invariants::invariants_3d(parse(t)?.to_dmat4()).context("invariants")?;
        table.rows.push((name.to_string(), inv));
    }
    print!("{table}");
    Ok(())
}
