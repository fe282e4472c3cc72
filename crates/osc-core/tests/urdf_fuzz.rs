//! A structured fuzzer of the model loaders (issue 14, part 2), run by `cargo test` with a fixed
//! seed and a case budget that fits CI.
//!
//! Every case starts from one of the bundled URDFs (`osc_models::MODELS`) and applies one to
//! three mutations: delete, duplicate or truncate elements, cut the text, hostile attribute
//! values (NaN, ±inf, 1e308, −0, empty, non-numbers, huge negative masses and inertias,
//! 10⁶-long names), zero and non-unit axes, other joint types (mimic, continuous, floating,
//! planar, unknown), renamed parents and children (cycles, missing and repeated parents),
//! transmissions without joints. Deep chains (10⁴ links) and random DH tables are separate
//! cases. Every case must return `Ok` or a typed `OscError` with a message — never panic or
//! take longer than a bound — and an accepted model must be physically valid: masses ≥ 0,
//! inertia tensors symmetric positive semi-definite, finite placements and axes, A(q)
//! positive definite at random q (for models small enough to build a workspace), and RNEA and
//! ABA finite there.

mod support;

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::time::{Duration, Instant};

use nalgebra::SymmetricEigen;
use osc_core::dynamics::{forward_dynamics, inverse_dynamics, ltdl_factor, mass_matrix};
use osc_core::model::dh::{DhRow, StandardDhRow, from_modified_dh, from_standard_dh};
use osc_core::spatial::{SpatialInertia, Transform};
use osc_core::{Model, OscError};
use support::rng::{UniformSource, XorShift64Star};

/// Cases per run: about 20 000 mutated files, a few seconds in the test profile.
const CASES: usize = 20_000;
/// No case may take longer (parse, checks and dynamics together).
const CASE_TIME_LIMIT: Duration = Duration::from_secs(2);

const HOSTILE_NUMBERS: &[&str] = &[
    "nan", "NaN", "inf", "-inf", "1e308", "-1e308", "1e309", "-0", "0", "", "abc", "1e-320",
    "-1e6", "1e6", "-3.5e-8", "0x10", "1,2", "  ", "1 2", "1 2 3 4",
];
const JOINT_TYPES: &[&str] = &[
    "revolute",
    "continuous",
    "prismatic",
    "fixed",
    "floating",
    "planar",
    "spherical",
    "",
    "REVOLUTE",
];
const ELEMENTS: &[&str] = &[
    "link",
    "joint",
    "inertial",
    "origin",
    "mass",
    "inertia",
    "axis",
    "parent",
    "child",
    "limit",
    "transmission",
    "robot",
];

/// Byte ranges [start, end) of every `<name …/>` or `<name …>…</name>` element of `xml`
/// (non-nested scan: the first closing tag of the same name ends the element).
fn elements(xml: &str, name: &str) -> Vec<(usize, usize)> {
    let open = format!("<{name}");
    let close = format!("</{name}>");
    let mut out = Vec::new();
    let mut from = 0;
    while let Some(i) = xml[from..].find(&open) {
        let start = from + i;
        let after = start + open.len();
        let next = xml[after..].chars().next();
        if !matches!(next, Some(' ' | '>' | '/' | '\n' | '\t' | '\r')) {
            from = after;
            continue;
        }
        let Some(gt) = xml[after..].find('>') else {
            break;
        };
        let tag_end = after + gt + 1;
        let end = if xml[..tag_end].ends_with("/>") {
            tag_end
        } else if let Some(c) = xml[tag_end..].find(&close) {
            tag_end + c + close.len()
        } else {
            tag_end
        };
        out.push((start, end));
        from = tag_end;
    }
    out
}

/// Byte ranges of every attribute value (inside the quotes) of `xml`.
fn attribute_values(xml: &str) -> Vec<(usize, usize)> {
    let bytes = xml.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i + 1 < bytes.len() {
        if bytes[i] == b'=' && (bytes[i + 1] == b'"' || bytes[i + 1] == b'\'') {
            let quote = bytes[i + 1];
            let start = i + 2;
            if let Some(len) = bytes[start..].iter().position(|&b| b == quote) {
                out.push((start, start + len));
                i = start + len;
            }
        }
        i += 1;
    }
    out
}

fn pick<'a, T>(rng: &mut XorShift64Star, items: &'a [T]) -> Option<&'a T> {
    if items.is_empty() {
        None
    } else {
        Some(&items[(rng.next_u64() % items.len() as u64) as usize])
    }
}

/// A byte index of `xml` on a char boundary, uniform.
fn boundary(rng: &mut XorShift64Star, xml: &str) -> usize {
    let mut i = (rng.next_u64() % (xml.len() as u64 + 1)) as usize;
    while !xml.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// Names used by `name=`, `link=` attributes of the file.
fn link_names(xml: &str) -> Vec<String> {
    let mut out = Vec::new();
    for (s, e) in elements(xml, "link") {
        let tag = &xml[s..e];
        if let Some(i) = tag.find("name=\"") {
            if let Some(len) = tag[i + 6..].find('"') {
                out.push(tag[i + 6..i + 6 + len].to_string());
            }
        }
    }
    out
}

/// One random mutation of `xml`.
fn mutate(rng: &mut XorShift64Star, xml: &str) -> String {
    let mut s = xml.to_string();
    match rng.next_u64() % 11 {
        0 => {
            // Delete an element.
            let name = pick(rng, ELEMENTS).unwrap();
            if let Some(&(a, b)) = pick(rng, &elements(&s, name)) {
                s.replace_range(a..b, "");
            }
        }
        1 => {
            // Duplicate an element in place.
            let name = pick(rng, ELEMENTS).unwrap();
            if let Some(&(a, b)) = pick(rng, &elements(&s, name)) {
                let copy = s[a..b].to_string();
                s.insert_str(b, &copy);
            }
        }
        2 => {
            // Cut the text.
            let i = boundary(rng, &s);
            s.truncate(i);
        }
        3 | 4 => {
            // A hostile attribute value.
            if let Some(&(a, b)) = pick(rng, &attribute_values(&s)) {
                let value = match rng.next_u64() % 6 {
                    0 if rng.next_u64() % 8 == 0 => "x".repeat(1_000_000),
                    1 => format!("{} {} {}", pick(rng, HOSTILE_NUMBERS).unwrap(), 0, 1),
                    _ => pick(rng, HOSTILE_NUMBERS).unwrap().to_string(),
                };
                s.replace_range(a..b, &value);
            }
        }
        5 => {
            // Another joint type.
            let joints = elements(&s, "joint");
            if let Some(&(a, b)) = pick(rng, &joints) {
                let tag = s[a..b].to_string();
                if let Some(i) = tag.find("type=\"") {
                    if let Some(len) = tag[i + 6..].find('"') {
                        let t = pick(rng, JOINT_TYPES).unwrap();
                        s.replace_range(a + i + 6..a + i + 6 + len, t);
                    }
                }
            }
        }
        6 => {
            // Re-point a parent or child (cycles, missing parents, repeated children).
            let names = link_names(&s);
            let which = if rng.next_u64() % 2 == 0 {
                "parent"
            } else {
                "child"
            };
            if let Some(&(a, b)) = pick(rng, &elements(&s, which)) {
                let target = match pick(rng, &names) {
                    Some(n) if rng.next_u64() % 4 != 0 => n.clone(),
                    _ => "no_such_link".to_string(),
                };
                s.replace_range(a..b, &format!("<{which} link=\"{target}\"/>"));
            }
        }
        7 => {
            // A mimic element in a joint.
            let joints = elements(&s, "joint");
            if let Some(&(a, b)) = pick(rng, &joints) {
                let tag = &s[a..b];
                if let Some(gt) = tag.find('>') {
                    if !tag[..=gt].ends_with("/>") {
                        let target = if rng.next_u64() % 2 == 0 {
                            "joint1"
                        } else {
                            "nothing"
                        };
                        let m = pick(rng, HOSTILE_NUMBERS).unwrap();
                        s.insert_str(
                            a + gt + 1,
                            &format!("<mimic joint=\"{target}\" multiplier=\"{m}\"/>"),
                        );
                    }
                }
            }
        }
        8 => {
            // A zero, non-unit or hostile axis.
            if let Some(&(a, b)) = pick(rng, &elements(&s, "axis")) {
                let xyz = match rng.next_u64() % 4 {
                    0 => "0 0 0".to_string(),
                    1 => "0 0 2".to_string(),
                    2 => "1e-300 0 0".to_string(),
                    _ => format!("{} 0 1", pick(rng, HOSTILE_NUMBERS).unwrap()),
                };
                s.replace_range(a..b, &format!("<axis xyz=\"{xyz}\"/>"));
            }
        }
        9 => {
            // A transmission without (or with an unknown) joint.
            if let Some(i) = s.rfind("</robot>") {
                let body = if rng.next_u64() % 2 == 0 {
                    "<transmission name=\"t\"><actuator name=\"m\"/></transmission>"
                } else {
                    "<transmission name=\"t\"><joint name=\"nope\"/><actuator name=\"m\"><mechanicalReduction>-5</mechanicalReduction></actuator></transmission>"
                };
                s.insert_str(i, body);
            }
        }
        _ => {
            // Random bytes at a random place.
            let i = boundary(rng, &s);
            let junk = pick(rng, &["<", ">", "&", "\"", "<!--", "<?xml?>", "\u{0}", "é"]).unwrap();
            s.insert_str(i, junk);
        }
    }
    s
}

/// The physical-validity check of an accepted model (module docs), with the reason it fails.
fn check_accepted(model: &Model, rng: &mut XorShift64Star) -> Result<(), String> {
    for (i, inertia) in model.inertias().iter().enumerate() {
        check_inertia(inertia).map_err(|e| format!("body {i}: {e}"))?;
    }
    for (i, j) in model.joints().iter().enumerate() {
        let p = &j.placement;
        if p.translation
            .iter()
            .chain(p.rotation.iter())
            .any(|v| !v.is_finite())
        {
            return Err(format!("joint {i}: non-finite placement"));
        }
    }
    for f in model.frames() {
        let p = &f.placement;
        if p.translation
            .iter()
            .chain(p.rotation.iter())
            .any(|v| !v.is_finite())
        {
            return Err(format!("frame {}: non-finite placement", f.name));
        }
    }
    let n = model.dof();
    if n == 0 || n > 64 {
        return Ok(()); // dynamics of large models: the deep-chain case
    }
    let mut data = model.create_data();
    for _ in 0..2 {
        let q = rng.vector(n, 3.0);
        let qd = rng.vector(n, 1.0);
        let tau = rng.vector(n, 5.0);
        let a = mass_matrix(model, &mut data, &q)
            .map_err(|e| format!("mass_matrix failed: {e}"))?
            .clone();
        if a.iter().any(|v| !v.is_finite()) {
            return Err("A(q) not finite".into());
        }
        match ltdl_factor(model, &mut data) {
            Ok(()) => {}
            // A model whose joints move no inertia has a singular A: a typed error is right.
            Err(OscError::SingularMatrix { .. }) => return Ok(()),
            Err(e) => return Err(format!("ltdl_factor: {e}")),
        }
        let eig = SymmetricEigen::new(a.clone()).eigenvalues;
        if eig.min() <= 0.0 {
            return Err(format!(
                "A(q) factored but not positive definite: {}",
                eig.min()
            ));
        }
        let t = inverse_dynamics(model, &mut data, &q, &qd, &tau)
            .map_err(|e| format!("inverse_dynamics: {e}"))?;
        if t.iter().any(|v| !v.is_finite()) {
            return Err("RNEA not finite".into());
        }
        match forward_dynamics(model, &mut data, &q, &qd, &tau) {
            Ok(qdd) if qdd.iter().all(|v| v.is_finite()) => {}
            Ok(_) => return Err("ABA not finite".into()),
            Err(OscError::SingularMatrix { .. }) => {}
            Err(e) => return Err(format!("forward_dynamics: {e}")),
        }
    }
    Ok(())
}

fn check_inertia(inertia: &SpatialInertia) -> Result<(), String> {
    if !(inertia.mass >= 0.0 && inertia.mass.is_finite()) {
        return Err(format!("mass {}", inertia.mass));
    }
    let i = &inertia.inertia_origin;
    if i.iter()
        .chain(inertia.first_moment.iter())
        .any(|v| !v.is_finite())
    {
        return Err("non-finite inertia".into());
    }
    if (i - i.transpose()).amax() > 1e-9 * i.amax().max(1e-300) {
        return Err("asymmetric inertia".into());
    }
    let scale = i.trace().abs().max(1e-300);
    let lambda = SymmetricEigen::new(*i).eigenvalues.min();
    // The loader repairs rounding-level violations (|λ_min| ≤ 1e-6 of the trace).
    if lambda < -1e-6 * scale {
        return Err(format!(
            "inertia not positive semi-definite (λ_min = {lambda:e})"
        ));
    }
    Ok(())
}

/// Loads `text` and checks the outcome; the panic message or the failed check on failure.
fn run_case(text: &str, rng: &mut XorShift64Star) -> Result<bool, String> {
    let start = Instant::now();
    let outcome = catch_unwind(AssertUnwindSafe(|| Model::from_urdf_str(text)));
    let accepted = match outcome {
        Err(panic) => {
            let message = panic
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            return Err(format!("panicked: {message}"));
        }
        Ok(Err(e)) => {
            if e.to_string().trim().is_empty() {
                return Err(format!("error without a message: {e:?}"));
            }
            false
        }
        Ok(Ok(model)) => {
            let checked = catch_unwind(AssertUnwindSafe(|| check_accepted(&model, rng)));
            match checked {
                Err(_) => return Err("the checks of the accepted model panicked".into()),
                Ok(Err(reason)) => return Err(format!("accepted an invalid model: {reason}")),
                Ok(Ok(())) => true,
            }
        }
    };
    let elapsed = start.elapsed();
    if elapsed > CASE_TIME_LIMIT {
        return Err(format!("took {elapsed:?}"));
    }
    Ok(accepted)
}

#[test]
fn mutated_bundled_urdfs_load_or_fail_with_a_typed_error() {
    let mut rng = XorShift64Star(0x5EED_F022);
    let seeds: Vec<&str> = osc_models::MODELS.iter().map(|m| m.urdf).collect();
    let (mut accepted, mut rejected) = (0usize, 0usize);
    let mut failures = Vec::new();
    for case in 0..CASES {
        let mut text = seeds[case % seeds.len()].to_string();
        for _ in 0..1 + rng.next_u64() % 3 {
            text = mutate(&mut rng, &text);
        }
        match run_case(&text, &mut rng) {
            Ok(true) => accepted += 1,
            Ok(false) => rejected += 1,
            Err(reason) => {
                if failures.len() < 5 {
                    let excerpt: String = text.chars().take(3000).collect();
                    failures.push(format!("case {case}: {reason}\n{excerpt}"));
                } else {
                    failures.push(format!("case {case}: {reason}"));
                }
            }
        }
    }
    println!("{CASES} mutated files: {accepted} accepted and valid, {rejected} typed errors");
    assert!(
        failures.is_empty(),
        "{} failing cases:\n{}",
        failures.len(),
        failures.join("\n\n")
    );
    // The mutations reach both outcomes.
    assert!(accepted > CASES / 20 && rejected > CASES / 20);
}

#[test]
fn a_ten_thousand_link_chain_loads_in_bounded_time() {
    let mut xml = String::from("<robot name=\"deep\"><link name=\"l0\"/>");
    let n = 10_000;
    for i in 1..=n {
        xml.push_str(&format!(
            "<link name=\"l{i}\"><inertial><mass value=\"1\"/><inertia ixx=\"0.01\" ixy=\"0\" \
             ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"/></inertial></link>\
             <joint name=\"j{i}\" type=\"revolute\"><parent link=\"l{}\"/><child link=\"l{i}\"/>\
             <origin xyz=\"0 0 0.01\"/><axis xyz=\"0 0 1\"/>\
             <limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>",
            i - 1
        ));
    }
    xml.push_str("</robot>");
    let start = Instant::now();
    let model = Model::from_urdf_str(&xml).unwrap();
    let elapsed = start.elapsed();
    println!("10⁴-link chain: loaded in {elapsed:?}");
    assert_eq!(model.dof(), n);
    assert!(elapsed < Duration::from_secs(10), "{elapsed:?}");
    assert!(check_accepted(&model, &mut XorShift64Star(3)).is_ok());
}

#[test]
fn random_dh_tables_build_or_fail_with_a_typed_error() {
    let mut rng = XorShift64Star(0xD4_7AB1E);
    let hostile = [
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        1e308,
        -1e308,
        -0.0,
        0.0,
        1e-320,
    ];
    let (mut built, mut rejected) = (0usize, 0usize);
    for case in 0..2_000 {
        let n = 1 + (rng.next_u64() % 8) as usize;
        let value = |rng: &mut XorShift64Star| {
            if rng.next_u64() % 10 == 0 {
                hostile[(rng.next_u64() % hostile.len() as u64) as usize]
            } else {
                rng.uniform(-2.0, 2.0)
            }
        };
        let inertia = |rng: &mut XorShift64Star, v: f64| {
            let m = if rng.next_u64() % 10 == 0 {
                v
            } else {
                rng.uniform(0.0, 5.0)
            };
            SpatialInertia::from_com(
                m,
                nalgebra::Vector3::new(0.0, 0.0, 0.1),
                nalgebra::Matrix3::identity() * 0.01,
            )
        };
        let standard = case % 2 == 1;
        let outcome = catch_unwind(AssertUnwindSafe(|| -> osc_core::Result<Model> {
            let mut rng = XorShift64Star(rng.next_u64() | 1);
            let tool = Some(Transform::identity());
            if standard {
                let mut rows = Vec::new();
                for _ in 0..n {
                    let (d, a, alpha, off) = (
                        value(&mut rng),
                        value(&mut rng),
                        value(&mut rng),
                        value(&mut rng),
                    );
                    let v = value(&mut rng);
                    rows.push(
                        StandardDhRow::revolute(d, a, alpha, off)
                            .with_inertia(inertia(&mut rng, v)?),
                    );
                }
                from_standard_dh("fuzz", &rows, tool)
            } else {
                let mut rows = Vec::new();
                for _ in 0..n {
                    let (alpha, a, d, off) = (
                        value(&mut rng),
                        value(&mut rng),
                        value(&mut rng),
                        value(&mut rng),
                    );
                    let v = value(&mut rng);
                    let row = if rng.next_u64() % 3 == 0 {
                        DhRow::prismatic(alpha, a, d, off)
                    } else {
                        DhRow::revolute(alpha, a, d, off)
                    };
                    rows.push(row.with_inertia(inertia(&mut rng, v)?));
                }
                from_modified_dh("fuzz", &rows, tool)
            }
        }));
        match outcome {
            Err(_) => panic!("case {case}: a DH builder panicked"),
            Ok(Err(e)) => {
                assert!(!e.to_string().is_empty());
                rejected += 1;
            }
            Ok(Ok(model)) => {
                if let Err(reason) = check_accepted(&model, &mut rng) {
                    panic!("case {case}: accepted an invalid DH model: {reason}");
                }
                built += 1;
            }
        }
    }
    println!("2000 DH tables: {built} built and valid, {rejected} typed errors");
    assert!(built > 500 && rejected > 100);
}
