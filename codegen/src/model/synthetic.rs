//! Synthetic serial chains, for measuring how the generator scales with the joint count and with
//! frames that are not axis-aligned (`codegen/examples/scaling.rs`, the tests).

/// A table of a serial chain of `n` revolute joints in `convention = "frames"`: joint origins
/// 0.2 m apart with small offsets, each turned (rpy) by +-90 degrees about x (axis-aligned, like
/// a D-H arm) or by (0.3, 0.2, 0.1) rad (`twisted`, like a CAD export with angled joints); links
/// with full inertia tensors.
///
/// ```
/// use codegen::model::{Robot, synthetic};
/// let robot = Robot::from_toml_str(&synthetic::chain_table(7, true)).unwrap().robot;
/// assert_eq!(robot.dof(), 7);
/// ```
pub fn chain_table(n: usize, twisted: bool) -> String {
    let mut t = format!("name = \"chain {n}{}\"\nconvention = \"frames\"\nangle_unit = \"rad\"\n", if twisted { " twisted" } else { "" });
    for i in 0..n {
        let rpy = if twisted {
            "[0.3, 0.2, 0.1]"
        } else if i % 2 == 1 {
            "[1.5707963267948966, 0, 0]"
        } else {
            "[-1.5707963267948966, 0, 0]"
        };
        t += &format!("[[joints]]\nkind = \"revolute\"\norigin = {{ xyz = [0.05, 0.02, 0.2], rpy = {rpy} }}\naxis = [0, 0, 1]\n");
    }
    for i in 0..n {
        t += &format!(
            "[[links]]\nmass = {}\ncom = [0.01, 0.02, 0.1]\ninertia = {{ xx = 0.02, yy = 0.03, zz = 0.025, xy = 0.001, xz = 0.0005, yz = 0.0002 }}\n",
            1.0 + 0.1 * i as f64
        );
    }
    t
}
