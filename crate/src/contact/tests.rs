//! Tests of the contact geometry and of the whole-wheelset evaluation.

use super::conicity::{equivalent_conicity, rigid_rest_position, rolling_radius_point, RollMode};
use super::*;
use crate::profile::{RailProfile, WheelProfile};

fn s1002_on_54e1(cant_ratio: f64) -> ContactModel {
    ContactModel::new(WheelProfile::s1002(), RailProfile::uic54_54e1(), WheelsetGeometry::standard(0.45, cant_ratio), ContactSettings::default()).expect("valid model")
}

#[test]
fn rails_are_placed_on_the_gauge() {
    let model = s1002_on_54e1(40.0);
    let (y, z) = model.rail_origin();
    // the crown centre sits ~ half a head width outside the gauge point, the top of rail at z = 0
    assert!(y > 0.7175 + 0.030 && y < 0.7175 + 0.036, "rail origin y {y}");
    assert!(z.abs() < 2e-4, "rail origin z {z}");
}

/// Wheelset state at rest on the rigid contact with the vertical position lowered by
/// `extra_indentation` (m); rolling at `speed` with Ω = V / r0.
fn loaded_state(model: &ContactModel, lateral: f64, yaw: f64, extra_indentation: f64, speed: f64) -> WheelsetState {
    let rest = rigid_rest_position(model, lateral, yaw, RollMode::Free).expect("rest position");
    WheelsetState { lateral, vertical: rest.vertical - extra_indentation, roll: rest.roll, yaw, forward_speed: speed, spin: speed / model.geometry.nominal_rolling_radius, ..WheelsetState::default() }
}

fn total_normal_force(wheel: &WheelContact) -> f64 {
    wheel.tread.normal_force + wheel.flange.normal_force
}

/// The paper's static wheel load 36.8 kN (30 000 kg × g / 8) on S1002/54E1 at 1:40: Hertz
/// predicts δ = (Q/K_H)^(2/3) with K_H ≈ 9e10 N/m^1.5 for these radii — tens of µm (the
/// reference §4 gives 66 µm at 50 kN, so ≈ 54 µm at 36.8 kN). Bisection on the height.
#[test]
fn static_wheel_load_gives_tens_of_micrometres() {
    let model = s1002_on_54e1(40.0);
    let mut cache = WheelsetContactCache::default();
    let wheel_load = 30_000.0 * 9.81 / 8.0;
    let (mut lo, mut hi) = (0.0, 200e-6);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        let contact = model.evaluate(&loaded_state(&model, 0.0, 0.0, mid, 0.0), &mut cache);
        if total_normal_force(&contact.left) < wheel_load {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let contact = model.evaluate(&loaded_state(&model, 0.0, 0.0, 0.5 * (lo + hi), 0.0), &mut cache);
    let tread = contact.left.tread;
    assert!((total_normal_force(&contact.left) / wheel_load - 1.0).abs() < 1e-6);
    let predicted = libm::pow(wheel_load / tread.hertz_stiffness, 2.0 / 3.0);
    assert!(tread.indentation > 20e-6 && tread.indentation < 80e-6, "δ = {} µm", tread.indentation * 1e6);
    assert!((tread.indentation / predicted - 1.0).abs() < 1e-6, "δ {} vs (Q/K_H)^(2/3) {}", tread.indentation, predicted);
    assert!(!contact.left.flange.in_contact && !contact.right.flange.in_contact, "centred wheelset touches only on the treads");
    // the resultant is vertical and sums both wheels; symmetric wheels: no lateral force
    let vertical = 2.0 * wheel_load * libm::cos(tread.contact_angle) + 2.0 * tread.creep_forces.lateral * libm::sin(tread.contact_angle);
    assert!((contact.force.z / vertical - 1.0).abs() < 1e-9, "ΣFz {} vs 2 N cos γ {vertical}", contact.force.z);
    assert!(contact.force.y.abs() < 1e-6 * wheel_load, "ΣFy {}", contact.force.y);
    println!("static load {wheel_load:.0} N: δ = {:.1} µm, K_H = {:.3e}, a = {:.2} mm, b = {:.2} mm, γ = {:.4}", tread.indentation * 1e6, tread.hertz_stiffness, tread.semi_axis_longitudinal * 1e3, tread.semi_axis_lateral * 1e3, tread.contact_angle);
}

/// Issue 3: the search works from centred running to hard flange contact (lateral ±15 mm, yaw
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
                    assert_eq!(pa.found, pb.found, "y {lateral} ψ {yaw}: warm/global disagree on {:?}", pa.candidate);
                    if pa.found {
                        assert!((pa.wheel_profile_coordinate - pb.wheel_profile_coordinate).abs() < 1e-7, "y {lateral} ψ {yaw}: s {} vs {}", pa.wheel_profile_coordinate, pb.wheel_profile_coordinate);
                        assert!((pa.normal_force - pb.normal_force).abs() < 1e-3 * (1.0 + pb.normal_force), "N {} vs {}", pa.normal_force, pb.normal_force);
                    }
                }
                assert!(total_normal_force(wa) > 0.0, "y {lateral} ψ {yaw}: a wheel without load");
            }
            let leading = if lateral > 0.0 { &a.left } else { &a.right };
            // beyond the jump (~6.3 mm) the rigid wheelset rides on its flange; further out it
            // climbs (contact moves towards the flange tip, the angle falls from ~1.08 rad)
            if lateral.abs() >= 0.0075 {
                let inward = if lateral > 0.0 { -1.0 } else { 1.0 };
                assert!(leading.flange.in_contact && leading.flange.contact_angle > 0.5 && inward * leading.flange.force.y > 0.0, "y {lateral}: flange contact expected, got {:?}", leading.flange);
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
    let contact = model.evaluate(&loaded_state(&model, 0.004, 0.0, 40e-6, 20.0), &mut WheelsetContactCache::default());
    assert!(contact.left.tread.rolling_radius > contact.right.tread.rolling_radius);
    assert!(contact.left.tread.creepages.longitudinal < 0.0 && contact.left.tread.creep_forces.longitudinal > 0.0, "{:?}", contact.left.tread.creepages);
    assert!(contact.moment.z < 0.0, "yaw moment {}", contact.moment.z);
    let flange = model.evaluate(&loaded_state(&model, 0.010, 0.0, 40e-6, 20.0), &mut WheelsetContactCache::default());
    assert!(flange.left.flange.in_contact && flange.left.flange.force.y < 0.0, "flange force {:?}", flange.left.flange.force);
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
    let points: Vec<(f64, f64)> = (0..=120).map(|i| {
        let y = -60.0 + i as f64;
        (y, -y / 20.0)
    }).collect();
    let cone = WheelProfile::from_points_mm("cone 1:20", &points, None, 0.0).expect("cone");
    let model = ContactModel::new(cone, RailProfile::uic54_54e1(), WheelsetGeometry::standard(0.45, 40.0), ContactSettings::default()).expect("model");
    let neglected = equivalent_conicity(&model, 0.003, RollMode::Neglected).expect("conicity");
    assert!((neglected / 0.05 - 1.0).abs() < 0.01, "roll neglected: γe {neglected}, rigid geometry 0.05");
    let free = equivalent_conicity(&model, 0.003, RollMode::Free).expect("conicity");
    let e = model.geometry.tape_circle_lateral();
    let expected = 0.05 / (1.0 - 0.05 * (0.300 + 0.45) / e);
    assert!((free / expected - 1.0).abs() < 0.01, "roll free: γe {free}, formula {expected}");
    println!("cone 1:20 on 54E1 1:40 at 3 mm: γe {neglected:.5} (roll neglected), {free:.5} (roll free; formula {expected:.5})");
}

/// S1002 on 54E1 at 1:40: Δr(y) grows on the tread and jumps when the contact leaves the tread
/// for the flange, near the flangeway clearance (a few mm): the contact changes region
/// (tread → flange) and Δr jumps by more than 5 mm (to roughly the flange-root height).
#[test]
fn s1002_on_54e1_jumps_from_tread_to_flange() {
    let model = s1002_on_54e1(40.0);
    let mut previous = rolling_radius_point(&model, 0.0, RollMode::Free).expect("Δr(0)");
    assert!(previous.radius_difference.abs() < 1e-9, "Δr(0) {}", previous.radius_difference);
    let mut jump_at = None;
    for i in 1..=100 {
        let y = i as f64 * 1e-4;
        let point = rolling_radius_point(&model, y, RollMode::Free).expect("Δr");
        if previous.left.candidate == Candidate::Tread && point.left.candidate == Candidate::Flange {
            jump_at = Some((y, previous, point));
            break;
        }
        previous = point;
    }
    let (y, before, after) = jump_at.expect("the left wheel reaches its flange within 10 mm");
    assert!(y > 0.003 && y < 0.009, "tread → flange at y = {y} m");
    let jump = after.radius_difference - before.radius_difference;
    assert!(jump > 5e-3, "Δr jumps by {jump} m at y = {y}");
    assert!(after.left.contact_angle > 1.0, "flange contact angle {}", after.left.contact_angle);
    println!("S1002/54E1 1:40: tread → flange at y = {:.1} mm, Δr {:.2} → {:.2} mm, s {:.1} → {:.1} mm", y * 1e3, before.radius_difference * 1e3, after.radius_difference * 1e3, before.left.wheel_profile_coordinate * 1e3, after.left.wheel_profile_coordinate * 1e3);
}

#[test]
fn bad_contact_parameters_are_refused() {
    let mut geometry = WheelsetGeometry::standard(0.45, 40.0);
    geometry.track_gauge = 1.2;
    let error = ContactModel::new(WheelProfile::s1002(), RailProfile::uic54_54e1(), geometry, ContactSettings::default()).unwrap_err();
    assert_eq!(error, ContactError::OutOfRange { field: "track_gauge", value: 1.2 });
    let settings = ContactSettings { poisson_ratio: 0.7, ..ContactSettings::default() };
    let error = ContactModel::new(WheelProfile::s1002(), RailProfile::uic54_54e1(), WheelsetGeometry::standard(0.45, 40.0), settings).unwrap_err();
    assert_eq!(error.to_string(), "poisson_ratio: 0.7 is out of range");
}


/// The drawn view puts each wheel on its rail: at the rest position the touching candidate's
/// gap is zero and its point lies on both drawn polylines' neighbourhoods.
#[test]
fn geometry_view_places_wheels_on_rails() {
    let model = s1002_on_54e1(40.0);
    let view = super::view::contact_geometry_view(&model, 0.007).expect("view");
    assert!(view.left_flange.found && view.left_flange.gap.abs() < 1e-9, "left flange gap {}", view.left_flange.gap);
    let near = |line: &Vec<[f64; 2]>, y: f64, z: f64| line.iter().any(|p| (p[0] - y).hypot(p[1] - z) < 1e-3);
    let p = view.left_flange.wheel_point;
    assert!(near(&view.left_wheel, p.y, p.z) && near(&view.left_rail, p.y, p.z), "contact point {p:?} not on the drawn profiles");
    assert!(view.right_wheel.iter().all(|p| p[0] < 0.0) && view.left_rail.iter().all(|p| p[0] > 0.0));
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
    let rolling = WheelsetState { spin: speed / radius, ..base };
    let contact = model.evaluate(&rolling, &mut WheelsetContactCache::default());
    let (left, right) = (contact.left.tread, contact.right.tread);
    assert!(left.creepages.longitudinal.abs() < 1e-4 && left.creepages.lateral.abs() < 1e-9, "{:?}", left.creepages);
    let expected_spin = -libm::sin(left.contact_angle) / radius;
    assert!((left.creepages.spin / expected_spin - 1.0).abs() < 1e-3, "spin {} vs −sin γ / r {expected_spin}", left.creepages.spin);
    assert!((right.creepages.spin + left.creepages.spin).abs() < 1e-9, "right spin {}", right.creepages.spin);

    let yaw = 2e-3;
    let yawed = WheelsetState { yaw, ..rolling };
    let contact = model.evaluate(&yawed, &mut WheelsetContactCache::default());
    let left = contact.left.tread;
    let expected = -yaw * libm::cos(left.contact_angle);
    assert!((left.creepages.lateral / expected - 1.0).abs() < 0.01, "η {} vs −ψ cos γ {expected}", left.creepages.lateral);
    assert!(left.creep_forces.lateral > 0.0 && contact.force.y > 0.0, "lateral creep force {} / ΣFy {}", left.creep_forces.lateral, contact.force.y);
}
