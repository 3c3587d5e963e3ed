//! The results page: written by `js10 simulate` and by `js10 view`, carrying the replay's data,
//! fetching nothing; malformed logs are refused with a message that says where and how to fix.
//! (`tests/browser/` opens the page in Chromium.)

mod common;

use common::{js10, scratch, stderr};
use js10_sim::report::{Identification, IdentifiedParameter, MAX_FRAMES, Page};
use serde_json::Value;
use std::path::Path;

/// The JSON the page embeds for its viewer.
fn page_data(html: &str) -> Value {
    let start = html.find(r#"<script type="application/json" id="page-data">"#).expect("the page embeds its data");
    let rest = &html[start..];
    let json = &rest[rest.find('>').unwrap() + 1..rest.find("</script>").unwrap()];
    serde_json::from_str(json).expect("the embedded data is JSON")
}

/// No URL that a browser would fetch: every `http(s)://` outside the licence comment is an XML
/// namespace name inside three.js (which `createElementNS` compares, never loads); outside the
/// embedded library and the plots' base64, nothing that loads a resource.
fn assert_fetches_nothing(html: &str) {
    let licence = html.find("<!-- three.js").unwrap()..html.find("-->\n<script type=\"application/json\" id=\"three-src\">").unwrap();
    for scheme in ["http://", "https://"] {
        for (at, _) in html.match_indices(scheme) {
            let url: String = html[at..].chars().take_while(|c| !matches!(c, '"' | '\'' | ' ' | ')' | '\\')).collect();
            assert!(licence.contains(&at) || url == "http://www.w3.org/1999/xhtml", "a URL in the page: {url}");
        }
    }
    let library = html.find(r#"<script type="application/json" id="three-src">"#).unwrap();
    let own = html[..library].to_string() + &html[library..][html[library..].find("</script>").unwrap()..];
    let own: String = own
        .split("data:image/png;base64,")
        .enumerate()
        .map(|(i, part)| if i == 0 { part } else { part.trim_start_matches(|c: char| c.is_ascii_alphanumeric() || "+/=".contains(c)) })
        .collect();
    for pattern in ["<script src", "<link", "src=\"http", "cdn", "@import", "fetch(", "xmlhttprequest", "websocket"] {
        assert!(!own.to_lowercase().contains(pattern), "the page contains `{pattern}`");
    }
    // A CSS url() (case matters: `URL.createObjectURL(` is the blob the library is imported from).
    assert!(!own.contains("url("), "the page contains a CSS url()");
}

/// Every column of a CSV log by name (the logs are written by `Log::write_csv`).
fn csv_column(path: &Path, name: &str) -> Vec<f64> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let i = lines.next().unwrap().split(',').position(|c| c == name).unwrap();
    lines.map(|l| l.split(',').nth(i).unwrap().parse().unwrap()).collect()
}

#[test]
fn simulate_writes_a_page_with_the_replay_the_numbers_and_the_plots() {
    let dir = scratch("simulate");
    let o = js10(&["simulate", "force", "--out", dir.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("index.html"));
    let html = std::fs::read_to_string(dir.join("index.html")).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>") && html.len() < 3_000_000, "{} bytes", html.len());
    assert_fetches_nothing(&html);
    let data = page_data(&html);
    let replay = &data["replays"][0];
    assert_eq!((replay["name"].as_str(), data["replays"].as_array().unwrap().len()), (Some("force"), 1));
    // Downsampled, the last row kept; 8 points a frame: base, six joint frames, end effector.
    let frames = replay["time"].as_array().unwrap().len();
    assert!(frames <= MAX_FRAMES && frames > MAX_FRAMES / 2, "{frames}");
    assert_eq!(replay["chain"][0].as_array().unwrap().len(), 8);
    assert_eq!(replay["time"][frames - 1].as_f64(), csv_column(&dir.join("force.csv"), "t").last().copied());
    // The drawn tip (forward kinematics of the logged q) is where the log says the end effector is.
    let (x, stride) = (csv_column(&dir.join("force.csv"), "x"), replay["stride"].as_u64().unwrap() as usize);
    for frame in [0, frames / 2] {
        let tip = replay["chain"][frame][7][0].as_f64().unwrap();
        assert!((tip - x[frame * stride]).abs() < 2e-6, "frame {frame}: {tip} vs {}", x[frame * stride]);
    }
    assert!(replay["wall"]["normal"].is_array() && replay["force"].as_array().unwrap().len() == frames);
    let comparison = data["comparisons"][0]["rows"].to_string();
    assert!(comparison.contains("below 10 N") && comparison.contains("peak impact force"), "{comparison}");
    assert_eq!(data["plots"][0]["file"], "force.png");
    assert!(data["plots"][0]["src"].as_str().unwrap().starts_with("data:image/png;base64,iVBOR"));
    assert!(data["identification"].is_null() && html.contains(r#"id="identification" hidden"#));
    std::fs::remove_dir_all(&dir).ok();
}

/// Every robot with generated code replays; its chain has a point per joint and two more.
#[test]
fn view_writes_a_page_for_a_log_of_any_fleet_robot() {
    let dir = scratch("fleet");
    for name in js10::fleet::ROBOTS {
        let dof = js10::with_generated_robot!(*name, m => m::DOF, _ => unreachable!("{name}"));
        let header: Vec<String> =
            ["t".to_string()].into_iter().chain((1..=dof).map(|i| format!("q{i}"))).chain(["x", "y", "z"].map(String::from)).collect();
        let rows: String = (0..5).map(|k| format!("{}\n", vec![format!("{}", k as f64 * 0.1); dof + 4].join(","))).collect();
        let log = dir.join(format!("{name}.csv"));
        std::fs::write(&log, format!("{}\n{rows}", header.join(","))).unwrap();
        let o = js10(&["view", log.to_str().unwrap(), "--robot", name]);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        let data = page_data(&std::fs::read_to_string(log.with_extension("html")).unwrap());
        assert_eq!(data["replays"][0]["chain"][4].as_array().unwrap().len(), dof + 2, "{name}");
        assert!(data["replays"][0]["reference"].is_null() && data["plots"].as_array().unwrap().is_empty());
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// A scenario's own log, with a wall and an explicit output.
#[test]
fn view_replays_a_scenario_log_with_a_wall() {
    let dir = scratch("wall");
    assert!(js10(&["simulate", "motion", "--out", dir.to_str().unwrap()]).status.success());
    let out = dir.join("replay.html");
    let log = dir.join("motion.csv");
    let o = js10(&["view", log.to_str().unwrap(), "--robot", "js10", "-o", out.to_str().unwrap(), "--wall", "0.6,0,0.3,-1,0,0"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let html = std::fs::read_to_string(&out).unwrap();
    assert_fetches_nothing(&html);
    let replay = &page_data(&html)["replays"][0];
    assert_eq!(replay["wall"]["normal"], serde_json::json!([-1.0, 0.0, 0.0]));
    assert!(replay["reference"].is_array() && replay["force"].is_null());
    std::fs::remove_dir_all(&dir).ok();
}

/// Malformed input: exit 1 and one line that says where and how to fix it, never a panic.
#[test]
fn view_rejects_malformed_logs_clearly() {
    let dir = scratch("malformed");
    let cases = [
        ("t,q1,q2,x,y,z\n0,0,0,1,0,0\n0.1,0,zero,1,0,0\n", "line 3, column `q2`: `zero` is not a number"),
        ("t,q1,q2,x,y,z\n0,0,0,1,0,0\n0.1,0,0\n", "line 3: 3 values but the header names 6 columns"),
        ("t,q1,x,y,z\n0,0,1,0,0\n", "no column `q2`"),
        ("t,q1,q1,x,y,z\n", "`q1` names an earlier column"),
        ("", "the log is empty"),
        ("t,q1,q2,x,y,z\n", "no rows"),
    ];
    for (i, (text, message)) in cases.iter().enumerate() {
        let log = dir.join(format!("bad{i}.csv"));
        std::fs::write(&log, text).unwrap();
        let o = js10(&["view", log.to_str().unwrap(), "--robot", "planar-2r"]);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{e}");
        assert!(e.contains(message) && e.contains(&format!("bad{i}.csv")) && !e.contains("panicked"), "{e}");
    }
    let o = js10(&["view", "no-such.csv", "--robot", "js10"]);
    assert!(o.status.code() == Some(1) && stderr(&o).contains("no-such.csv"), "{}", stderr(&o));
    let o = js10(&["view", "no-such.csv", "--robot", "r2d2"]);
    assert!(o.status.code() == Some(1) && stderr(&o).contains("puma560-akb"), "{}", stderr(&o));
    std::fs::remove_dir_all(&dir).ok();
}

/// The identification section renders from a synthetic fit. The page is left in the target
/// folder for the browser test (tests/browser), which checks that it draws.
#[test]
fn an_identification_fit_gets_its_section() {
    let time: Vec<f64> = (0..200).map(|k| k as f64 * 0.01).collect();
    let measured: Vec<Vec<f64>> = (1..=2).map(|j| time.iter().map(|t| (j as f64 * t).sin()).collect()).collect();
    let predicted = measured.iter().map(|m| m.iter().map(|v| 0.97 * v).collect()).collect();
    let mut page = Page::new("synthetic identification", "a made-up fit");
    page.set_identification(Identification {
        title: "Identification: a synthetic fit".into(),
        parameters: vec![IdentifiedParameter { name: "m2 (kg)".into(), estimate: 1.49, reference: Some(1.5) }],
        time,
        measured,
        predicted,
    });
    let html = page.to_html().unwrap();
    assert_fetches_nothing(&html);
    let data = page_data(&html);
    assert_eq!(data["identification"]["parameters"][0]["estimate"], 1.49);
    assert_eq!(data["identification"]["measured"].as_array().unwrap().len(), 2);
    let path = Path::new(env!("CARGO_TARGET_TMPDIR")).join("identification-page.html");
    page.write(&path).unwrap();
}
