//! `js10 view LOG.csv --robot NAME`: the results page for one log in the scenarios' format, on
//! any robot with a table (the replay's kinematics come from the table).

use super::eval::parse_vector;
use clap::Args;
use codegen::model::Robot;
use js10_sim::Log;
use js10_sim::report::{Page, Replay, WallGeometry};
use std::path::{Path, PathBuf};

#[derive(Args)]
#[command(group = clap::ArgGroup::new("source").required(true).args(["robot", "table"]))]
pub struct ViewArgs {
    /// The log: CSV with a header, columns t, q1..qn (rad; m for prismatic joints) and x, y, z
    /// (m); x_d, y_d, z_d (reference) and f_x, f_y, f_z (contact force, N) are drawn when present.
    log: PathBuf,
    /// The robot the log is of: `js10` or a fleet table's name (e.g. `puma560-akb`).
    #[arg(long)]
    robot: Option<String>,
    /// Or the robot's table (TOML, or URDF with a `.urdf` extension).
    #[arg(long)]
    table: Option<PathBuf>,
    /// The page to write [default: the log's name with `.html`, beside it].
    #[arg(short, long)]
    out: Option<PathBuf>,
    /// A wall to draw: a point on it and its outward normal, `px,py,pz,nx,ny,nz` (m).
    #[arg(long, allow_hyphen_values = true)]
    wall: Option<String>,
}

/// The fleet's tables, built in so that `--robot` needs no path; `tests/view.rs` checks that
/// every robot in `js10::fleet::ROBOTS` is here.
const TABLES: [(&str, &str); 6] = [
    ("js10", js10_dynamics::TABLE_TOML),
    ("lbr7", include_str!("../../robots/lbr7.toml")),
    ("planar-2r", include_str!("../../robots/planar-2r.toml")),
    ("puma560-akb", include_str!("../../robots/puma560-akb.toml")),
    ("scara", include_str!("../../robots/scara.toml")),
    ("ur5", include_str!("../../robots/ur5.urdf")),
];

fn robot(args: &ViewArgs) -> Result<(String, Robot), String> {
    if let Some(path) = &args.table {
        let robot = Robot::from_path(path).map_err(|e| e.to_string())?.robot;
        return Ok((path.display().to_string(), robot));
    }
    let name = args.robot.as_deref().unwrap_or_default();
    Ok((name.to_string(), builtin_robot(name).map_err(|e| format!("{e} or --table TABLE"))?))
}

/// The built-in table of robot `name` (`js10` or a fleet table's stem).
pub(super) fn builtin_robot(name: &str) -> Result<Robot, String> {
    let Some((_, text)) = TABLES.iter().find(|(n, _)| *n == name) else {
        let names: Vec<&str> = TABLES.iter().map(|(n, _)| *n).collect();
        return Err(format!("unknown robot `{name}`; give one of {}", names.join(", ")));
    };
    builtin(name, text)
}

/// A built-in table (TOML, or URDF when it starts with `<`) as a robot.
fn builtin(name: &str, text: &str) -> Result<Robot, String> {
    let loaded = if text.trim_start().starts_with('<') { Robot::from_urdf_str(text, None) } else { Robot::from_toml_str(text) };
    Ok(loaded.map_err(|e| format!("the built-in table of `{name}`: {e}"))?.robot)
}

fn wall(text: &str) -> Result<WallGeometry, String> {
    let v = parse_vector("wall", text, 6)?;
    let length = (v[3] * v[3] + v[4] * v[4] + v[5] * v[5]).sqrt();
    if length == 0.0 {
        return Err("--wall: the normal (the last three values) must not be zero".into());
    }
    Ok(WallGeometry { point: [v[0], v[1], v[2]], normal: [v[3] / length, v[4] / length, v[5] / length] })
}

fn default_out(log: &Path) -> PathBuf {
    log.with_extension("html")
}

pub fn run(args: &ViewArgs) -> Result<(), String> {
    let (name, robot) = robot(args)?;
    let log = Log::read_csv(&args.log).map_err(|e| format!("{}: {e}", args.log.display()))?;
    let file = args.log.file_name().map_or_else(|| "log".into(), |f| f.to_string_lossy().into_owned());
    let mut replay = Replay::from_log("log", &file, &log, &robot).map_err(|e| format!("{}: {e}", args.log.display()))?;
    if let Some(text) = &args.wall {
        replay = replay.with_wall(wall(text)?);
    }
    let mut page = Page::new(&format!("Replay of {file}"), &format!("Written by js10 view from {file} on {name} ({}).", robot.name));
    page.add_replay(replay);
    let out = args.out.clone().unwrap_or_else(|| default_out(&args.log));
    page.write(&out)?;
    println!("wrote {} ({} rows of {file} on {name})", out.display(), log.rows());
    Ok(())
}
