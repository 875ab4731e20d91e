//! The planner's distances and the current-pose observations against hand geometry.
use parry3d_f64::na::Vector3;

use super::*;

#[test]
fn planner_distances_match_hand_geometry() {
    let text = hover_scenario("")
        + &uav_block([5.0, 5.0, 10.0], "fov = { shape = \"ball\", radius = 2.0 }")
        + "[[targets]]\nposition = [5.0, 15.0, 10.0]\nshape = { kind = \"ball\", radius = 1.0 }\n"
        + "[[obstacles]]\nposition = [15.0, 5.0, 10.0]\nshape = { kind = \"cuboid\", half_extents = [1.0, 1.0, 1.0] }\n";
    let world = world_from(&text);
    let q = world.configuration(0).unwrap();
    // Ball FOV (r = 2) to ball target (r = 1) 10 m apart: 7 m, pulling along +y.
    let rho = world.target_distance(0, 0, &q).unwrap();
    assert!((rho.distance - 7.0).abs() < 1e-9);
    assert!((rho.gradient[1] + 1.0).abs() < 1e-9);
    // Body (r = 0.25) to the cube face at x = 14: 8.75 m.
    let zeta = world.obstacle_distance(0, 0, &q, 100.0).unwrap();
    assert!((zeta.distance - 8.75).abs() < 1e-9);
    let mut near = Vec::new();
    world.obstacles_near(0, &q, 9.0, &mut near).unwrap();
    assert_eq!(near, vec![0]);
    world.obstacles_near(0, &q, 5.0, &mut near).unwrap();
    assert!(near.is_empty());
    assert!(world.configuration_free(0, &q).unwrap());
    assert!(!world
        .configuration_free(0, &[14.5, 5.0, 10.0, 0.0])
        .unwrap());
}

#[test]
fn observed_distances_match_hand_geometry_and_the_planner_at_the_current_pose() {
    let text = hover_scenario("")
        + &uav_block([5.0, 5.0, 10.0], "yaw = 0.7")
        + "[[targets]]\nposition = [5.0, 25.0, 0.5]\n"
        + "[[obstacles]]\nposition = [15.0, 5.0, 10.0]\nyaw = 0.4\nshape = { kind = \"cuboid\", half_extents = [1.0, 1.0, 1.0] }\n"
        + "[[obstacles]]\nposition = [5.0, 12.0, 10.0]\nshape = { kind = \"ball\", radius = 1.5 }\n";
    let world = world_from(&text);
    let q = world.configuration(0).unwrap();
    // Cone of half-angle 0.5 rad, range 20 m, apex at (5, 5, 10): the target ball (r = 0.5) at
    // 20 m horizontally, 9.5 m down. In the vertical plane through the axis and the target's
    // centre (r = 20, z = -9.5 from the apex) the nearest point is on the slant side, so
    // ρ = 20 cos 0.5 - 9.5 sin 0.5 - 0.5 (distance to the side's line, minus the radius).
    let rho = world.current_target_separation(0, 0).unwrap();
    let expected = 20.0 * 0.5f64.cos() - 9.5 * 0.5f64.sin() - 0.5;
    assert!(
        (rho.distance - expected).abs() < 1e-9,
        "{rho:?} vs {expected}"
    );
    let planner = world.target_distance(0, 0, &q).unwrap();
    assert!((rho.distance - planner.distance).abs() < 1e-9);
    let towards = planner.closest_on_other - planner.closest_on_carried;
    assert!((rho.towards - towards).norm() < 1e-9);
    // Body ball (r = 0.25) to the ball obstacle 7 m away along +y: 5.25 m, pointing +y.
    let ball = world.current_obstacle_separation(0, 1, 15.0).unwrap();
    assert!((ball.distance - 5.25).abs() < 1e-12);
    assert!((ball.towards - Vector3::new(0.0, 5.25, 0.0)).norm() < 1e-12);
    // The turned cube, against the planner's ζ; and beyond the range it is infinite.
    let cube = world.current_obstacle_separation(0, 0, 15.0).unwrap();
    let zeta = world.obstacle_distance(0, 0, &q, 15.0).unwrap();
    assert!((cube.distance - zeta.distance).abs() < 1e-9);
    assert!((cube.towards - (zeta.closest_on_other - zeta.closest_on_carried)).norm() < 1e-9);
    let far = world.current_obstacle_separation(0, 0, 5.0).unwrap();
    assert_eq!(far.distance, f64::INFINITY);
    let (mut near, mut hits) = (Vec::new(), Vec::new());
    world
        .obstacles_near_now(0, 15.0, &mut near, &mut hits)
        .unwrap();
    assert_eq!(near, vec![0, 1]);
}
