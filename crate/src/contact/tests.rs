//! Tests of the contact geometry and of the whole-wheelset evaluation.

use super::conicity::{equivalent_conicity, rigid_rest_position, rolling_radius_point, RollMode};
use super::*;
use crate::profile::{RailProfile, WheelProfile};

fn s1002_on_54e1(cant_ratio: f64) -> ContactModel {
    ContactModel::new(
        WheelProfile::s1002(),
        RailProfile::uic54_54e1(),
        WheelsetGeometry::standard(0.45, cant_ratio),
        ContactSettings::default(),
    )
    .expect("valid model")
}

#[test]
fn rails_are_placed_on_the_gauge() {
    let model = s1002_on_54e1(40.0);
    let (y, z) = model.rail_origin();
    // the crown centre sits ~ half a head width outside the gauge point, the top of rail at z = 0
    assert!(
        y > 0.7175 + 0.030 && y < 0.7175 + 0.036,
        "rail origin y {y}"
    );
    assert!(z.abs() < 2e-4, "rail origin z {z}");
}

/// Wheelset state at rest on the rigid contact with the vertical position lowered by
/// `extra_indentation` (m); rolling at `speed` with Ω = V / r0.
fn loaded_state(
    model: &ContactModel,
    lateral: f64,
    yaw: f64,
    extra_indentation: f64,
    speed: f64,
) -> WheelsetState {
    let rest = rigid_rest_position(model, lateral, yaw, RollMode::Free).expect("rest position");
    WheelsetState {
        lateral,
        vertical: rest.vertical - extra_indentation,
        roll: rest.roll,
        yaw,
        forward_speed: speed,
        spin: speed / model.geometry.nominal_rolling_radius,
        ..WheelsetState::default()
    }
}

fn total_normal_force(wheel: &WheelContact) -> f64 {
    wheel.tread.normal_force + wheel.flange.normal_force
}

/// As [`loaded_state`], with the height and roll then adjusted (Newton, finite-difference
/// Jacobian) until both wheels carry the load the centred wheelset carries at `indentation` —
/// the axle loads a vehicle's suspension imposes. The loaded contact's stiffness changes with
/// the lateral shift (conformal patches, see `geometry::PatchNodes`), so the rigid rest pose
/// plus a fixed indentation would load the two wheels unequally.
fn equally_loaded_state(model: &ContactModel, lateral: f64, yaw: f64, indentation: f64, speed: f64) -> WheelsetState {
    let loads = |state: &WheelsetState| {
        let c = model.evaluate(state, &mut WheelsetContactCache::default());
        [total_normal_force(&c.left), total_normal_force(&c.right)]
    };
    let target = loads(&loaded_state(model, 0.0, 0.0, indentation, 0.0))[0];
    let mut state = loaded_state(model, lateral, yaw, indentation, speed);
    for _ in 0..30 {
        let q = loads(&state);
        let residual = [q[0] - target, q[1] - target];
        if residual[0].abs().max(residual[1].abs()) < 1e-6 * target {
            break;
        }
        let h = 1e-7;
        let dq_dz = loads(&WheelsetState { vertical: state.vertical + h, ..state });
        let dq_dphi = loads(&WheelsetState { roll: state.roll + h / 0.75, ..state });
        let j = [[(dq_dz[0] - q[0]) / h, (dq_dphi[0] - q[0]) / (h / 0.75)], [(dq_dz[1] - q[1]) / h, (dq_dphi[1] - q[1]) / (h / 0.75)]];
        let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
        let dz = (residual[0] * j[1][1] - residual[1] * j[0][1]) / det;
        let dphi = (j[0][0] * residual[1] - j[1][0] * residual[0]) / det;
        state.vertical -= dz;
        state.roll -= dphi;
    }
    state
}

/// The extra indentation of the centred wheelset below its rigid rest height at which each
/// wheel carries `wheel_load` (N), by bisection.
fn indentation_for_wheel_load(model: &ContactModel, wheel_load: f64) -> f64 {
    let mut cache = WheelsetContactCache::default();
    let (mut lo, mut hi) = (0.0, 200e-6);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        let contact = model.evaluate(&loaded_state(model, 0.0, 0.0, mid, 0.0), &mut cache);
        if total_normal_force(&contact.left) < wheel_load {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The paper's static wheel load 36.8 kN (30 000 kg × g / 8) on S1002/54E1 at 1:40: Hertz
/// predicts δ = (Q/K_H)^(2/3) with K_H ≈ 9e10 N/m^1.5 for these radii — tens of µm (the
/// reference §4 gives 66 µm at 50 kN, so ≈ 54 µm at 36.8 kN). Bisection on the height.
#[test]
fn static_wheel_load_gives_tens_of_micrometres() {
    let model = s1002_on_54e1(40.0);
    let mut cache = WheelsetContactCache::default();
    let wheel_load = 30_000.0 * 9.81 / 8.0;
    let indentation = indentation_for_wheel_load(&model, wheel_load);
    let contact = model.evaluate(&loaded_state(&model, 0.0, 0.0, indentation, 0.0), &mut cache);
    let tread = contact.left.tread;
    assert!((total_normal_force(&contact.left) / wheel_load - 1.0).abs() < 1e-6);
    let predicted = libm::pow(wheel_load / tread.hertz_stiffness, 2.0 / 3.0);
    assert!(
        tread.indentation > 20e-6 && tread.indentation < 80e-6,
        "δ = {} µm",
        tread.indentation * 1e6
    );
    assert!(
        (tread.indentation / predicted - 1.0).abs() < 1e-6,
        "δ {} vs (Q/K_H)^(2/3) {}",
        tread.indentation,
        predicted
    );
    assert!(
        !contact.left.flange.in_contact && !contact.right.flange.in_contact,
        "centred wheelset touches only on the treads"
    );
    // the resultant is vertical and sums both wheels; symmetric wheels: no lateral force
    let vertical = 2.0 * wheel_load * libm::cos(tread.contact_angle)
        + 2.0 * tread.creep_forces.lateral * libm::sin(tread.contact_angle);
    assert!(
        (contact.force.z / vertical - 1.0).abs() < 1e-9,
        "ΣFz {} vs 2 N cos γ {vertical}",
        contact.force.z
    );
    assert!(
        contact.force.y.abs() < 1e-6 * wheel_load,
        "ΣFy {}",
        contact.force.y
    );
    println!("static load {wheel_load:.0} N: δ = {:.1} µm, K_H = {:.3e}, a = {:.2} mm, b = {:.2} mm, γ = {:.4}", tread.indentation * 1e6, tread.hertz_stiffness, tread.semi_axis_longitudinal * 1e3, tread.semi_axis_lateral * 1e3, tread.contact_angle);
}

/// The search works from centred running to hard flange contact (lateral ±15 mm, yaw
/// ±25 mrad): a warm-started sweep gives the same contacts as a fresh global search, every wheel
/// carries load, and at large shifts the leading wheel touches on its flange (γ > 1 rad).
#[test]
fn search_works_from_centred_to_hard_flange_contact() {
    let model = s1002_on_54e1(40.0);
    let mut warm = WheelsetContactCache::default();
    let mut flange_seen = false;
    for &yaw in &[-0.025, 0.0, 0.025] {
        let mut lateral: f64 = -0.015;
        while lateral <= 0.015 + 1e-12 {
            let state = loaded_state(&model, lateral, yaw, 40e-6, 20.0);
            let a = model.evaluate(&state, &mut warm);
            let b = model.evaluate(&state, &mut WheelsetContactCache::default());
            for (wa, wb) in [(&a.left, &b.left), (&a.right, &b.right)] {
                for (pa, pb) in [(&wa.tread, &wb.tread), (&wa.flange, &wb.flange)] {
                    assert_eq!(
                        pa.found, pb.found,
                        "y {lateral} ψ {yaw}: warm/global disagree on {:?}",
                        pa.candidate
                    );
                    if pa.found {
                        assert!(
                            (pa.wheel_profile_coordinate - pb.wheel_profile_coordinate).abs()
                                < 1e-7,
                            "y {lateral} ψ {yaw}: s {} vs {}",
                            pa.wheel_profile_coordinate,
                            pb.wheel_profile_coordinate
                        );
                        assert!(
                            (pa.normal_force - pb.normal_force).abs()
                                < 1e-3 * (1.0 + pb.normal_force),
                            "N {} vs {}",
                            pa.normal_force,
                            pb.normal_force
                        );
                    }
                }
                assert!(
                    total_normal_force(wa) > 0.0,
                    "y {lateral} ψ {yaw}: a wheel without load"
                );
            }
            let leading = if lateral > 0.0 { &a.left } else { &a.right };
            // beyond the jump (~6.3 mm) the rigid wheelset rides on its flange; further out it
            // climbs (contact moves towards the flange tip, the angle falls from ~1.08 rad)
            if lateral.abs() >= 0.0075 {
                let inward = if lateral > 0.0 { -1.0 } else { 1.0 };
                assert!(
                    leading.flange.in_contact
                        && leading.flange.contact_angle > 0.5
                        && inward * leading.flange.force.y > 0.0,
                    "y {lateral}: flange contact expected, got {:?}",
                    leading.flange
                );
                flange_seen = true;
            }
            lateral += 0.0005;
        }
    }
    assert!(flange_seen);
}

/// A wheelset shifted left rolls on a larger radius on the left: the longitudinal creep forces
/// give a yaw moment turning it back to the right (negative), and the flange force on the left
/// wheel pushes it back (negative y) — the signs the dynamics relies on.
#[test]
fn creep_and_flange_forces_restore_a_shifted_wheelset() {
    let model = s1002_on_54e1(40.0);
    let contact = model.evaluate(
        &loaded_state(&model, 0.004, 0.0, 40e-6, 20.0),
        &mut WheelsetContactCache::default(),
    );
    assert!(contact.left.tread.rolling_radius > contact.right.tread.rolling_radius);
    assert!(
        contact.left.tread.creepages.longitudinal < 0.0
            && contact.left.tread.creep_forces.longitudinal > 0.0,
        "{:?}",
        contact.left.tread.creepages
    );
    assert!(contact.moment.z < 0.0, "yaw moment {}", contact.moment.z);
    let flange = model.evaluate(
        &loaded_state(&model, 0.010, 0.0, 40e-6, 20.0),
        &mut WheelsetContactCache::default(),
    );
    assert!(
        flange.left.flange.in_contact && flange.left.flange.force.y < 0.0,
        "flange force {:?}",
        flange.left.flange.force
    );
    // spin on the left flange (γ > 0, Ω about +y): φ = −Ω sin γ / V < 0, so the spin creep
    // force on the wheel points along +y_c (Kalker Fy = −C23 φ > 0), towards the flange side
    let f = flange.left.flange;
    assert!(f.creepages.spin < 0.0, "spin {}", f.creepages.spin);
}

/// Reference §8: a purely conical 1:20 wheel. Roll neglected → γe = 0.05 exactly (the contact
/// stays on one rail point and the wheel radius changes by y/20); roll free on the rounded
/// 54E1 crown at 1:40 → γe = γ / (1 − γ (R_rail + r0)/e) = 0.05 / (1 − 0.05·0.75/0.75) ≈ 0.0526.
#[test]
fn conical_wheel_gives_rigid_geometry_conicity() {
    let points: Vec<(f64, f64)> = (0..=120)
        .map(|i| {
            let y = -60.0 + i as f64;
            (y, -y / 20.0)
        })
        .collect();
    let cone = WheelProfile::from_points_mm("cone 1:20", &points, None, 0.0).expect("cone");
    let model = ContactModel::new(
        cone,
        RailProfile::uic54_54e1(),
        WheelsetGeometry::standard(0.45, 40.0),
        ContactSettings::default(),
    )
    .expect("model");
    let neglected = equivalent_conicity(&model, 0.003, RollMode::Neglected).expect("conicity");
    assert!(
        (neglected / 0.05 - 1.0).abs() < 0.01,
        "roll neglected: γe {neglected}, rigid geometry 0.05"
    );
    let free = equivalent_conicity(&model, 0.003, RollMode::Free).expect("conicity");
    let e = model.geometry.tape_circle_lateral();
    let expected = 0.05 / (1.0 - 0.05 * (0.300 + 0.45) / e);
    assert!(
        (free / expected - 1.0).abs() < 0.01,
        "roll free: γe {free}, formula {expected}"
    );
    println!("cone 1:20 on 54E1 1:40 at 3 mm: γe {neglected:.5} (roll neglected), {free:.5} (roll free; formula {expected:.5})");
}

/// S1002 on 54E1 at 1:40: Δr(y) grows on the tread and jumps when the contact leaves the tread
/// for the flange, near the flangeway clearance (a few mm): the contact changes region
/// (tread → flange) and Δr jumps by more than 5 mm (to roughly the flange-root height).
#[test]
fn s1002_on_54e1_jumps_from_tread_to_flange() {
    let model = s1002_on_54e1(40.0);
    let mut previous = rolling_radius_point(&model, 0.0, RollMode::Free).expect("Δr(0)");
    assert!(
        previous.radius_difference.abs() < 1e-9,
        "Δr(0) {}",
        previous.radius_difference
    );
    let mut jump_at = None;
    for i in 1..=100 {
        let y = i as f64 * 1e-4;
        let point = rolling_radius_point(&model, y, RollMode::Free).expect("Δr");
        if previous.left.candidate == Candidate::Tread && point.left.candidate == Candidate::Flange
        {
            jump_at = Some((y, previous, point));
            break;
        }
        previous = point;
    }
    let (y, before, after) = jump_at.expect("the left wheel reaches its flange within 10 mm");
    assert!(y > 0.003 && y < 0.009, "tread → flange at y = {y} m");
    let jump = after.radius_difference - before.radius_difference;
    assert!(jump > 5e-3, "Δr jumps by {jump} m at y = {y}");
    assert!(
        after.left.contact_angle > 1.0,
        "flange contact angle {}",
        after.left.contact_angle
    );
    println!(
        "S1002/54E1 1:40: tread → flange at y = {:.1} mm, Δr {:.2} → {:.2} mm, s {:.1} → {:.1} mm",
        y * 1e3,
        before.radius_difference * 1e3,
        after.radius_difference * 1e3,
        before.left.wheel_profile_coordinate * 1e3,
        after.left.wheel_profile_coordinate * 1e3
    );
}

#[test]
fn bad_contact_parameters_are_refused() {
    let mut geometry = WheelsetGeometry::standard(0.45, 40.0);
    geometry.track_gauge = 1.2;
    let error = ContactModel::new(
        WheelProfile::s1002(),
        RailProfile::uic54_54e1(),
        geometry,
        ContactSettings::default(),
    )
    .unwrap_err();
    assert_eq!(
        error,
        ContactError::OutOfRange {
            field: "track_gauge",
            value: 1.2,
            range: "above the flange back spacing and < 2 m"
        }
    );
    let settings = ContactSettings {
        poisson_ratio: 0.7,
        ..ContactSettings::default()
    };
    let error = ContactModel::new(
        WheelProfile::s1002(),
        RailProfile::uic54_54e1(),
        WheelsetGeometry::standard(0.45, 40.0),
        settings,
    )
    .unwrap_err();
    assert_eq!(error.to_string(), "poisson_ratio: 0.7 is out of range (the model accepts 0 … 0.5)");
}

/// The drawn view puts each wheel on its rail: at the rest position the touching candidate's
/// gap is zero and its point lies on both drawn polylines' neighbourhoods.
#[test]
fn geometry_view_places_wheels_on_rails() {
    let model = s1002_on_54e1(40.0);
    let view = super::view::contact_geometry_view(&model, 0.007).expect("view");
    assert!(
        view.left_flange.found && view.left_flange.gap.abs() < 1e-9,
        "left flange gap {}",
        view.left_flange.gap
    );
    let near = |line: &Vec<[f64; 2]>, y: f64, z: f64| {
        line.iter().any(|p| (p[0] - y).hypot(p[1] - z) < 1e-3)
    };
    let p = view.left_flange.wheel_point;
    assert!(
        near(&view.left_wheel, p.y, p.z) && near(&view.left_rail, p.y, p.z),
        "contact point {p:?} not on the drawn profiles"
    );
    assert!(
        view.right_wheel.iter().all(|p| p[0] < 0.0) && view.left_rail.iter().all(|p| p[0] > 0.0)
    );
    assert!(super::view::contact_geometry_view(&model, 0.5).is_err());
}

/// Creepage kinematics (Kalker's definitions, see the module doc): a centred wheelset rolling
/// at Ω = V / r_contact has no longitudinal or lateral creepage and spin −Ω sin γ / V on the
/// left wheel (+ on the right); yawed by ψ it slips laterally with η = −ψ cos γ (the wheel
/// material moves to the right of its rail when it heads left), and the rail pushes it left.
#[test]
fn creepages_follow_rigid_body_kinematics() {
    let model = s1002_on_54e1(40.0);
    let speed = 20.0;
    let base = loaded_state(&model, 0.0, 0.0, 50e-6, speed);
    let first = model.evaluate(&base, &mut WheelsetContactCache::default());
    let radius = first.left.tread.rolling_radius;
    let rolling = WheelsetState {
        spin: speed / radius,
        ..base
    };
    let contact = model.evaluate(&rolling, &mut WheelsetContactCache::default());
    let (left, right) = (contact.left.tread, contact.right.tread);
    assert!(
        left.creepages.longitudinal.abs() < 1e-4 && left.creepages.lateral.abs() < 1e-9,
        "{:?}",
        left.creepages
    );
    let expected_spin = -libm::sin(left.contact_angle) / radius;
    assert!(
        (left.creepages.spin / expected_spin - 1.0).abs() < 1e-3,
        "spin {} vs −sin γ / r {expected_spin}",
        left.creepages.spin
    );
    assert!(
        (right.creepages.spin + left.creepages.spin).abs() < 1e-9,
        "right spin {}",
        right.creepages.spin
    );

    let yaw = 2e-3;
    let yawed = WheelsetState { yaw, ..rolling };
    let contact = model.evaluate(&yawed, &mut WheelsetContactCache::default());
    let left = contact.left.tread;
    let expected = -yaw * libm::cos(left.contact_angle);
    assert!(
        (left.creepages.lateral / expected - 1.0).abs() < 0.01,
        "η {} vs −ψ cos γ {expected}",
        left.creepages.lateral
    );
    assert!(
        left.creep_forces.lateral > 0.0 && contact.force.y > 0.0,
        "lateral creep force {} / ΣFy {}",
        left.creep_forces.lateral,
        contact.force.y
    );
}

/// Linear lateral stability of the paper's vehicle (Wickens; Iwnicki, Handbook of Railway
/// Vehicle Dynamics, ch. 7) with the wheelset's lateral force and yaw moment linearised from
/// this contact model itself (S1002/54E1 at 1:40, 36.8 kN: Kalker creep, spin and
/// gravitational stiffness, central differences in y, ψ, ẏ, ψ̇ at 20 m/s; the rate terms
/// scale with 1/V). Lateral and yaw of 4 wheelsets, 2 bogie frames 10 m apart with wheelsets
/// at ±1 m, and the carbody (Table 1: 1000 kg / 1000 kg·m², 3000 kg / 3000 kg·m², 20 000 kg
/// / 200 000 kg·m²; carbody roll left out), on the Table 2 suspension: per axlebox 1 MN/m
/// longitudinal and lateral, 10 kN·s/m, the longitudinal springs at ±0.5275 m (wheelset yaw
/// stiffness 2·k_x·b² = 0.556 MN·m/rad); per bogie side 1 MN/m lateral with 50 kN·s/m, and
/// 1 MN/m with 500 kN·s/m longitudinal at ±0.5275 m.
///
/// The wheelset is linearised at equal wheel loads (the loaded contact's stiffness depends on
/// the lateral shift, see [`equally_loaded_state`]).
///
/// Finding (issue: the simulated vehicle's lateral motion grows at 20 m/s and hunts at
/// 36.88 m/s): the linear critical speed of the whole vehicle is 9.5 m/s, a carbody
/// lateral mode (bogies and wheelsets in phase) driven by the wheelsets'
/// kinematic motion through the very soft primary yaw stiffness; a single bogie under a
/// carbody held fixed is stable to 29.5 m/s, and ten times the primary stiffness
/// (10 MN/m) lifts the vehicle's critical speed to 44.25 m/s (44.5 before the spin moment), above 36.88 m/s. So the
/// instability the simulation shows is the genuine behaviour of these parameters, not a sign
/// error. (With the one-point contact of the deepest gap minimum, before the contact patch
/// averages of `geometry::PatchNodes`, the three were 13.75, 42.75 and 78.25 m/s: the loaded
/// S1002/54E1 contact is near two-point on the tread, which raises its small-amplitude
/// conicity.)
#[test]
fn paper_vehicle_linear_critical_speed_lies_below_twenty_metres_per_second() {
    use nalgebra::{DMatrix, SMatrix};
    let model = s1002_on_54e1(40.0);
    let speed = 20.0;
    let indentation = indentation_for_wheel_load(&model, 36.8e3); // checked below
    let centred = equally_loaded_state(&model, 0.0, 0.0, indentation, speed);
    let radius = model
        .evaluate(&centred, &mut WheelsetContactCache::default())
        .left
        .tread
        .rolling_radius;
    let spin = speed / radius;
    let load = |s: &WheelsetState| {
        let c = model.evaluate(s, &mut WheelsetContactCache::default());
        (c.force.y, c.moment.z, total_normal_force(&c.left))
    };
    let (_, _, q) = load(&WheelsetState { spin, ..centred });
    assert!(
        (q / 36.8e3 - 1.0).abs() < 0.05,
        "wheel load {q} N vs 36.8 kN"
    );
    // Jacobian of −(Fy, Mz) with respect to (y, ψ) and, times V, to (ẏ, ψ̇)
    let h = 1e-5;
    let mut stiffness = SMatrix::<f64, 2, 2>::zeros();
    let mut damping_times_speed = SMatrix::<f64, 2, 2>::zeros();
    for column in 0..2 {
        let pose = |sign: f64| {
            let (y, psi) = if column == 0 {
                (sign * h, 0.0)
            } else {
                (0.0, sign * h)
            };
            WheelsetState {
                spin,
                ..equally_loaded_state(&model, y, psi, indentation, speed)
            }
        };
        let rate = |sign: f64| {
            let base = WheelsetState { spin, ..centred };
            if column == 0 {
                WheelsetState {
                    lateral_rate: sign * h,
                    ..base
                }
            } else {
                WheelsetState {
                    yaw_rate: sign * h,
                    ..base
                }
            }
        };
        let ((fp, mp, _), (fm, mm, _)) = (load(&pose(1.0)), load(&pose(-1.0)));
        stiffness[(0, column)] = -(fp - fm) / (2.0 * h);
        stiffness[(1, column)] = -(mp - mm) / (2.0 * h);
        let ((fp, mp, _), (fm, mm, _)) = (load(&rate(1.0)), load(&rate(-1.0)));
        damping_times_speed[(0, column)] = -(fp - fm) / (2.0 * h) * speed;
        damping_times_speed[(1, column)] = -(mp - mm) / (2.0 * h) * speed;
    }
    // Wickens' signs: Fy = −2f22 (ẏ/V − ψ) → K_yψ < 0 < C_yy; Mz = −2f11 b0 (λ y / r0 + b0 ψ̇ / V)
    // → K_ψy > 0 < C_ψψ; and 2f22 from ψ equals 2f22 from ẏ/V (same creepage η)
    assert!(
        stiffness[(0, 1)] < 0.0
            && stiffness[(1, 0)] > 0.0
            && damping_times_speed[(0, 0)] > 0.0
            && damping_times_speed[(1, 1)] > 0.0,
        "K {stiffness} C·V {damping_times_speed}"
    );
    assert!(
        (stiffness[(0, 1)] + damping_times_speed[(0, 0)]).abs()
            < 0.02 * damping_times_speed[(0, 0)],
        "2f22 from ψ {} vs from ẏ/V {}",
        -stiffness[(0, 1)],
        damping_times_speed[(0, 0)]
    );

    struct Suspension {
        primary_stiffness: f64,
        carbody_free: bool,
    }
    let max_growth_rate = |velocity: f64, suspension: &Suspension| -> f64 {
        let (m_w, i_w, m_b, i_b, m_c, i_c) = (1000.0, 1000.0, 3000.0, 3000.0, 20000.0, 200000.0);
        let b = 0.5275;
        let k_p = suspension.primary_stiffness;
        let (k_py, k_ppsi, c_py, c_ppsi) =
            (2.0 * k_p, 2.0 * k_p * b * b, 2.0 * 10e3, 2.0 * 10e3 * b * b);
        let (k_sy, k_spsi, c_sy, c_spsi) = (
            2.0 * 1e6,
            2.0 * 1e6 * b * b,
            2.0 * 50e3,
            2.0 * 500e3 * b * b,
        );
        // y, ψ of wheelsets 0..3 (0..8), bogies 0..1 (8..12), carbody (12, 13)
        let n = if suspension.carbody_free { 14 } else { 12 };
        let mut mk = DMatrix::<f64>::zeros(n, n);
        let mut mc = DMatrix::<f64>::zeros(n, n);
        let mut mass = vec![m_w, i_w, m_w, i_w, m_w, i_w, m_w, i_w, m_b, i_b, m_b, i_b];
        if suspension.carbody_free {
            mass.extend([m_c, i_c]);
        }
        let couple = |k: &mut DMatrix<f64>, d: &[(usize, f64)], value: f64| {
            for &(i, di) in d {
                for &(j, dj) in d {
                    if i < n && j < n {
                        k[(i, j)] += value * di * dj;
                    }
                }
            }
        };
        for (bogie, xb) in [(0usize, 5.0), (1, -5.0)] {
            let (yb, pb) = (8 + 2 * bogie, 9 + 2 * bogie);
            for (j, x) in [(0usize, 1.0), (1, -1.0)] {
                let (iy, ip) = (4 * bogie + 2 * j, 4 * bogie + 2 * j + 1);
                for r in 0..2 {
                    for c in 0..2 {
                        mk[(iy + r, iy + c)] += stiffness[(r, c)];
                        mc[(iy + r, iy + c)] += damping_times_speed[(r, c)] / velocity;
                    }
                }
                couple(&mut mk, &[(iy, 1.0), (yb, -1.0), (pb, -x)], k_py);
                couple(&mut mc, &[(iy, 1.0), (yb, -1.0), (pb, -x)], c_py);
                couple(&mut mk, &[(ip, 1.0), (pb, -1.0)], k_ppsi);
                couple(&mut mc, &[(ip, 1.0), (pb, -1.0)], c_ppsi);
            }
            couple(&mut mk, &[(yb, 1.0), (12, -1.0), (13, -xb)], k_sy);
            couple(&mut mc, &[(yb, 1.0), (12, -1.0), (13, -xb)], c_sy);
            couple(&mut mk, &[(pb, 1.0), (13, -1.0)], k_spsi);
            couple(&mut mc, &[(pb, 1.0), (13, -1.0)], c_spsi);
        }
        let mut system = DMatrix::<f64>::zeros(2 * n, 2 * n);
        for i in 0..n {
            system[(i, n + i)] = 1.0;
            for j in 0..n {
                system[(n + i, j)] = -mk[(i, j)] / mass[i];
                system[(n + i, n + j)] = -mc[(i, j)] / mass[i];
            }
        }
        // time in units of 0.01 s keeps the matrix entries near 1 for the QR iteration
        let system = system * 0.01;
        match nalgebra::linalg::Schur::try_new(system, 1e-12, 100_000) {
            Some(schur) => schur
                .complex_eigenvalues()
                .iter()
                .map(|e| e.re / 0.01)
                .fold(f64::NEG_INFINITY, f64::max),
            None => f64::NAN,
        }
    };
    let critical_speed = |suspension: Suspension| {
        (16..=400)
            .map(|i| f64::from(i) * 0.25)
            .find(|&v| !(max_growth_rate(v, &suspension) <= 0.0))
    };
    let vehicle = critical_speed(Suspension {
        primary_stiffness: 1e6,
        carbody_free: true,
    });
    let bogie_under_fixed_carbody = critical_speed(Suspension {
        primary_stiffness: 1e6,
        carbody_free: false,
    });
    let stiff_primary = critical_speed(Suspension {
        primary_stiffness: 10e6,
        carbody_free: true,
    });
    println!("linearised contact K {stiffness} C·V {damping_times_speed}");
    println!("linear critical speed: vehicle {vehicle:?} m/s, bogie under a fixed carbody {bogie_under_fixed_carbody:?} m/s, vehicle with a 10 MN/m primary {stiff_primary:?} m/s");
    // the simulation's lateral motion grows at 20 m/s (simulate module docs)
    assert!(
        vehicle.is_some_and(|v| v < 20.0),
        "vehicle linear critical speed {vehicle:?} m/s vs 20 m/s where the simulation grows"
    );
    let nca_speed = 36.88;
    // the carbody mode goes first: a bogie under a carbody held fixed is stable to a higher speed
    assert!(
        bogie_under_fixed_carbody.is_some_and(|v| vehicle.is_some_and(|w| v > w)),
        "bogie under a fixed carbody: {bogie_under_fixed_carbody:?} m/s vs the vehicle {vehicle:?} m/s"
    );
    assert!(
        stiff_primary.is_none_or(|v| v > nca_speed),
        "10 MN/m primary: {stiff_primary:?} m/s vs {nca_speed} m/s"
    );
}


/// The centred wheelset 50 µm into its rails, rolling at `speed` without slip at its tread
/// contacts' rolling radius (Ω = V / r).
fn rolling_centred(model: &ContactModel, speed: f64) -> WheelsetState {
    let base = loaded_state(model, 0.0, 0.0, 50e-6, speed);
    let radius = model.evaluate(&base, &mut WheelsetContactCache::default()).left.tread.rolling_radius;
    WheelsetState { spin: speed / radius, ..base }
}

/// The rails' irregularities are geometry, not velocities of steel (module docs,
/// "Irregularities are geometry"): a wheelset that rolls exactly along rails turned by a
/// lateral slope α — shifted with them, yawed by α, moving sideways at V·α — slips as it does
/// on straight rails (the creepages equal those of the centred wheelset to second order in α,
/// here α² = 1e-6), while the same wheelset moving sideways at V·α without yaw has the lateral
/// creepage of that velocity, η = α cos γ (Kalker's η = ẏ/V − ψ in the contact plane).
#[test]
fn wheelset_rolling_along_aligned_rails_does_not_slip_on_their_slope() {
    let model = s1002_on_54e1(40.0);
    let speed = 20.0;
    let straight = rolling_centred(&model, speed);
    let reference = model.evaluate(&straight, &mut WheelsetContactCache::default());
    let (shift, slope) = (4e-3, 1e-3);
    let aligned = RailState { lateral: shift, lateral_slope: slope, ..RailState::default() };
    let following = WheelsetState {
        lateral: straight.lateral + shift,
        yaw: libm::atan(slope),
        lateral_rate: speed * slope,
        left_rail: aligned,
        right_rail: aligned,
        ..straight
    };
    let contact = model.evaluate(&following, &mut WheelsetContactCache::default());
    for (on_aligned, on_straight) in [(contact.left.tread, reference.left.tread), (contact.right.tread, reference.right.tread)] {
        let (a, b) = (on_aligned.creepages, on_straight.creepages);
        assert!(
            (a.longitudinal - b.longitudinal).abs() < 1e-6 && (a.lateral - b.lateral).abs() < 1e-6 && (a.spin - b.spin).abs() < 1e-5,
            "creepages on the aligned rails {a:?}, on straight rails {b:?}"
        );
        assert!(
            (on_aligned.normal_force / on_straight.normal_force - 1.0).abs() < 1e-3 && on_aligned.indentation_rate.abs() < 1e-6,
            "N {} vs {}, δ̇ {}",
            on_aligned.normal_force,
            on_straight.normal_force,
            on_aligned.indentation_rate
        );
        // the same creep forces (the spin's lateral force included)
        let (fa, fb) = (on_aligned.creep_forces, on_straight.creep_forces);
        assert!(
            (fa.longitudinal - fb.longitudinal).abs() < 1e-3 * on_straight.normal_force && (fa.lateral - fb.lateral).abs() < 1e-3 * on_straight.normal_force,
            "creep forces on the aligned rails {fa:?}, on straight rails {fb:?}"
        );
    }
    // the same wheelset not yawing: it slides sideways over the rails at V·α
    let sliding = WheelsetState { yaw: 0.0, ..following };
    let contact = model.evaluate(&sliding, &mut WheelsetContactCache::default());
    let left = contact.left.tread;
    let expected = slope * libm::cos(left.contact_angle) + reference.left.tread.creepages.lateral;
    assert!((left.creepages.lateral / expected - 1.0).abs() < 0.01, "η {} vs α cos γ {expected}", left.creepages.lateral);
}

/// A wheelset over a vertical dip of both rails (slope θ = 1e-3 at the wheelset) slips and
/// indents as the same motion relative to level rails: following the dip (centre lowered with
/// the rails, descending at V·θ) it slips exactly as on level rails (to second order in θ) and
/// its indentation does not change; held level over the dip it is a wheelset that descends at
/// V·θ onto level rails — indentation rate V·θ along the normal (n_z ≈ cos γ), and the lateral
/// creepage that vertical motion has in the inclined contact plane (θ sin γ), nothing more.
/// The rail's slope carries the contact point ahead by r·θ, where the wheel's rotation moves
/// its material downwards at V·θ: the dip never enters as a velocity of the rail.
#[test]
fn vertical_dip_acts_as_the_relative_vertical_motion_only() {
    let model = s1002_on_54e1(40.0);
    let speed = 20.0;
    let level = rolling_centred(&model, speed);
    let (depth, slope) = (-3e-3, 1e-3);
    let dip = RailState { vertical: depth, vertical_slope: slope, ..RailState::default() };
    let following = WheelsetState { vertical: level.vertical + depth, vertical_rate: speed * slope, left_rail: dip, right_rail: dip, ..level };
    let held_level = WheelsetState { vertical_rate: 0.0, ..following };
    let descending = WheelsetState { vertical_rate: -speed * slope, ..level };
    let evaluate = |state: &WheelsetState| model.evaluate(state, &mut WheelsetContactCache::default());
    let cases = [(evaluate(&following), evaluate(&level)), (evaluate(&held_level), evaluate(&descending))];
    for (over_dip, on_level) in cases {
        for (a, b) in [(over_dip.left.tread, on_level.left.tread), (over_dip.right.tread, on_level.right.tread)] {
            let (ca, cb) = (a.creepages, b.creepages);
            assert!(
                (ca.longitudinal - cb.longitudinal).abs() < 1e-6 && (ca.lateral - cb.lateral).abs() < 1e-6 && (ca.spin - cb.spin).abs() < 1e-5,
                "creepages over the dip {ca:?}, of the same relative motion on level rails {cb:?}"
            );
            assert!((a.indentation_rate - b.indentation_rate).abs() < 1e-3 * speed * slope, "δ̇ over the dip {}, on level rails {}", a.indentation_rate, b.indentation_rate);
        }
    }
    let (follow, held) = (cases[0].0.left.tread, cases[1].0.left.tread);
    assert!(follow.indentation_rate.abs() < 1e-3 * speed * slope, "following: δ̇ {}", follow.indentation_rate);
    let expected = speed * slope * held.normal[2];
    assert!((held.indentation_rate / expected - 1.0).abs() < 1e-3, "held level: δ̇ {} vs V θ n_z {expected}", held.indentation_rate);
    let lateral = -slope * libm::sin(held.contact_angle);
    assert!((held.creepages.lateral / lateral - 1.0).abs() < 0.01, "held level: η {} vs −θ sin γ {lateral}", held.creepages.lateral);
}

/// `creep_coefficient_factor` k multiplies Kalker's coefficients (Polach's reduction factor
/// k_A = k_S, Wear 258, 2005): Kalker's linear forces of the whole wheelset are exactly k
/// times the unreduced ones (k = 0.5 is a power of two, so bit for bit; k = 0.7 to rounding),
/// with the normal contact and the creepages untouched. (Polach's law with reduced
/// coefficients: `polach::tests`.)
#[test]
fn creep_coefficient_factor_scales_the_linear_creep_forces_exactly() {
    let model_with = |creep_model: CreepModel, factor: f64| {
        let settings = ContactSettings { creep_model, creep_coefficient_factor: factor, ..ContactSettings::default() };
        ContactModel::new(WheelProfile::s1002(), RailProfile::uic54_54e1(), WheelsetGeometry::standard(0.45, 40.0), settings).expect("valid model")
    };
    let speed = 20.0;
    // a yawed, shifted, slipping wheelset 50 µm into its rails: all three creepages nonzero
    let state = |model: &ContactModel, yaw: f64, slip: f64| WheelsetState { lateral_rate: 0.01, spin: speed / 0.45 * (1.0 + slip), ..loaded_state(model, 2e-3, yaw, 50e-6, speed) };
    let forces = |model: &ContactModel, yaw: f64, slip: f64| {
        let c = model.evaluate(&state(model, yaw, slip), &mut WheelsetContactCache::default());
        (c.left.tread, c.right.tread)
    };
    let (full_left, full_right) = forces(&model_with(CreepModel::KalkerLinear, 1.0), 1e-4, 1e-4);
    assert!(full_left.in_contact && full_right.in_contact);
    for (factor, tolerance) in [(0.5, 0.0), (0.7, 1e-13)] {
        let (left, right) = forces(&model_with(CreepModel::KalkerLinear, factor), 1e-4, 1e-4);
        for (reduced, full) in [(left, full_left), (right, full_right)] {
            assert_eq!(reduced.normal_force, full.normal_force);
            assert_eq!(reduced.creepages, full.creepages);
            for (name, r, f) in [
                ("Fx", reduced.creep_forces.longitudinal, full.creep_forces.longitudinal),
                ("Fy", reduced.creep_forces.lateral, full.creep_forces.lateral),
                ("Mz", reduced.creep_forces.spin_moment, full.creep_forces.spin_moment),
            ] {
                assert!(f != 0.0 && (r - factor * f).abs() <= tolerance * f.abs(), "k {factor} {name}: {r} vs {} × {f}", factor);
            }
        }
    }
}

/// A creep-coefficient factor outside 0 < k ≤ 1 is refused, naming the field.
#[test]
fn creep_coefficient_factor_outside_zero_to_one_is_refused() {
    for factor in [0.0, -0.5, 1.2, f64::NAN] {
        let settings = ContactSettings { creep_coefficient_factor: factor, ..ContactSettings::default() };
        let error = ContactModel::new(WheelProfile::s1002(), RailProfile::uic54_54e1(), WheelsetGeometry::standard(0.45, 40.0), settings).unwrap_err();
        assert!(matches!(error, ContactError::OutOfRange { field: "creep_coefficient_factor", .. }), "{factor}: {error}");
    }
}
