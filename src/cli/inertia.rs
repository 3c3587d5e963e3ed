//! `js10 inertia MESH --density RHO`: a link's mass properties from a closed triangle mesh (the
//! CAD tool's mass-properties step), printed with the TOML to paste into a table.

use super::eval::parse_vector;
use clap::Args;
use codegen::model::mesh::{Amount, Mesh, Placement};
use std::path::PathBuf;

#[derive(Args)]
#[command(group = clap::ArgGroup::new("amount").required(true).args(["density", "mass"]))]
pub struct InertiaArgs {
    /// The mesh: STL (binary or ASCII) or OBJ, closed and consistently oriented.
    mesh: PathBuf,
    /// Density, kg/m^3 (of the mesh after --scale).
    #[arg(long)]
    density: Option<f64>,
    /// Or the link's total mass, kg.
    #[arg(long)]
    mass: Option<f64>,
    /// The mesh's origin in the link frame, m: x,y,z.
    #[arg(long, allow_hyphen_values = true, default_value = "0,0,0")]
    origin: String,
    /// The mesh's orientation in the link frame: roll,pitch,yaw about fixed x, y, z, degrees.
    #[arg(long, allow_hyphen_values = true, default_value = "0,0,0")]
    rpy: String,
    /// Multiplies the mesh's coordinates (0.001 for a CAD export in millimetres).
    #[arg(long, default_value_t = 1.0)]
    scale: f64,
}

pub fn run(args: &InertiaArgs) -> Result<(), String> {
    let origin = parse_vector("origin", &args.origin, 3)?;
    let rpy: Vec<f64> = parse_vector("rpy", &args.rpy, 3)?.into_iter().map(f64::to_radians).collect();
    let amount = match (args.density, args.mass) {
        (Some(rho), _) => Amount::Density(rho),
        (_, Some(m)) => Amount::Mass(m),
        _ => return Err("give --density RHO (kg/m^3) or --mass M (kg)".into()),
    };
    let mesh = Mesh::from_path(&args.mesh).and_then(|m| m.scaled(args.scale)).map_err(|e| e.to_string())?;
    let placement = Placement::from_xyz_rpy([origin[0], origin[1], origin[2]], [rpy[0], rpy[1], rpy[2]]);
    let p = mesh.mass_properties(amount, &placement).map_err(|e| e.to_string())?;
    // Rounding noise (e.g. 1e-20 products of inertia of a symmetric part) is printed as 0.
    let clean = |x: f64, scale: f64| if x.abs() <= 1e-12 * scale { 0.0 } else { x };
    let size = p.volume.cbrt().max(p.com.amax());
    let com = p.com.map(|x| clean(x, size));
    let i = p.inertia.map(|x| clean(x, p.inertia.amax()));
    println!("# {}: {} triangles, volume {:.6e} m^3", args.mesh.display(), mesh.triangle_count(), p.volume);
    println!("# mass {:.6} kg; centre of mass and inertia about it in the link frame:", p.mass);
    println!("[[links]]");
    println!("mass = {:?}", p.mass);
    println!("com = [{:?}, {:?}, {:?}]", com.x, com.y, com.z);
    println!(
        "inertia = {{ xx = {:?}, yy = {:?}, zz = {:?}, xy = {:?}, xz = {:?}, yz = {:?} }}",
        i[(0, 0)],
        i[(1, 1)],
        i[(2, 2)],
        i[(0, 1)],
        i[(0, 2)],
        i[(1, 2)]
    );
    let amount = match amount {
        Amount::Density(rho) => format!("density = {rho:?}"),
        Amount::Mass(m) => format!("mass = {m:?}"),
    };
    println!("# or, to recompute from the mesh whenever it changes (rpy in the table's angle unit; here degrees):");
    println!(
        "# mesh = {{ file = {:?}, {amount}, origin = {{ xyz = [{}], rpy = [{}] }}, scale = {:?} }}",
        args.mesh.display().to_string(),
        args.origin,
        args.rpy,
        args.scale
    );
    Ok(())
}
