//! The command line as a user runs it: the JSON record holds the 81 components of every
//! tensor under the estimate's name, `--quiet` prints only results, files are written, and bad
//! input ends with an error message naming the file and line, a non-zero status, no panic.

use std::process::Command;

fn granmod(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_granmod"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("the binary runs")
}

const FIXTURE: &str = "fixtures/lmp_hooke_history/packing.dump.gz";

#[test]
fn analyze_json_holds_every_tensor() {
    let out = granmod(&["analyze", FIXTURE, "--kn", "1e5", "--ks", "4e4", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("stdout is JSON only");
    assert_eq!(v["schema"], "granmod.analysis/1");
    for name in ["voigt", "best_fit", "piecewise", "network"] {
        let e = &v["estimates"][name];
        assert_eq!(e["components"].as_array().map(Vec::len), Some(81), "{name}");
        assert_eq!(
            e["stiffness_mandel"].as_array().map(Vec::len),
            Some(6),
            "{name}"
        );
        assert!(e["moduli"]["youngs"].as_f64().unwrap() > 0.0, "{name}");
    }
    assert_eq!(v["packing"]["particles"], 2000);
    assert!(
        v["estimates"]["voigt"]["closed_form"]["deviation_youngs"]
            .as_f64()
            .unwrap()
            .abs()
            < 1e-12
    );
}

#[test]
fn quiet_prints_one_line_per_estimate() {
    let out = granmod(&[
        "analyze",
        FIXTURE,
        "--ks-ratio",
        "0.4",
        "--kn",
        "1e5",
        "--quiet",
        "--estimates",
        "voigt,best-fit",
    ]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 2, "{text}");
    assert!(lines[0].starts_with("voigt E=") && lines[1].starts_with("best_fit E="));
}

#[test]
fn hertz_mindlin_from_the_liggghts_deck() {
    // The LIGGGHTS fixture's material: Young's modulus 1e7, Poisson ratio 0.3.
    let out = granmod(&[
        "analyze",
        "fixtures/liggghts_hertz/packing.dump.gz",
        "--hertz",
        "1e7:0.3",
        "--quiet",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        String::from_utf8(out.stdout)
            .unwrap()
            .contains("network E=")
    );
}

#[test]
fn info_contacts_and_tile_write_what_they_say() {
    let out = granmod(&["info", FIXTURE]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("2000 spheres (3D)") && text.contains("void ratio"),
        "{text}"
    );
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("c.csv");
    let local = dir.path().join("c.dump");
    let out = granmod(&[
        "contacts",
        FIXTURE,
        "--csv",
        csv.to_str().unwrap(),
        "--local",
        local.to_str().unwrap(),
    ]);
    assert!(out.status.success());
    assert_eq!(
        std::fs::read_to_string(&csv).unwrap().lines().count(),
        4337 + 1
    );
    let out = granmod(&[
        "contacts",
        FIXTURE,
        "--contacts-from",
        local.to_str().unwrap(),
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["contacts"], 4337);
    let tiled = dir.path().join("t.dump.gz");
    let out = granmod(&[
        "tile",
        FIXTURE,
        "--reps",
        "2x1x1",
        "-o",
        tiled.to_str().unwrap(),
    ]);
    assert!(out.status.success());
    let out = granmod(&["info", tiled.to_str().unwrap(), "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["particles"], 4000);
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    for (args, want) in [
        (
            vec!["info", "tests/bad_inputs/nan_value.dump"],
            "nan_value.dump:11",
        ),
        (vec!["info", "no/such/file.dump"], "no/such/file.dump"),
        (vec!["analyze", FIXTURE], "give a contact law"),
        (vec!["analyze", FIXTURE, "--kn=-1", "--ks", "1"], "kn = -1"),
        (
            vec!["info", FIXTURE, "--frame", "banana"],
            "frame selection",
        ),
        (
            vec![
                "analyze",
                FIXTURE,
                "--kn",
                "1",
                "--ks",
                "1",
                "--local-policy",
                "magic",
            ],
            "--local-policy",
        ),
    ] {
        let out = granmod(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} succeeded");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: {err}");
    }
}

/// `--print-scene` prints the scene the flags stand for; running that scene with `granmod run`
/// gives the same results as the flags did.
#[test]
fn print_scene_runs_the_same() {
    let flags = [
        "analyze",
        FIXTURE,
        "--kn",
        "1e5",
        "--ks",
        "4e4",
        "--estimates",
        "voigt,best-fit,network",
        "--solver",
        "cg",
        "--tol",
        "1e-9",
        "--no-rotations",
        "-q",
    ];
    let mut printing = flags.to_vec();
    printing.extend(["--print-scene", "--dry-run"]);
    let out = granmod(&printing);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let toml = String::from_utf8(out.stdout).unwrap();
    assert!(
        toml.contains("solver = \"cg\"") && toml.contains("rotations = false"),
        "{toml}"
    );
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("scene.toml");
    std::fs::write(&path, &toml).unwrap();
    let direct = granmod(&flags);
    let via_scene = granmod(&["run", path.to_str().unwrap()]);
    assert!(
        via_scene.status.success(),
        "{}",
        String::from_utf8_lossy(&via_scene.stderr)
    );
    assert_eq!(direct.stdout, via_scene.stdout);
    assert_eq!(String::from_utf8_lossy(&direct.stdout).lines().count(), 3);
}

/// `--explain` prints the plan: a Voigt-only run with a contact dump skips the search, the
/// local fabrics and the network.
#[test]
fn explain_prints_the_plan() {
    let out = granmod(&[
        "analyze",
        FIXTURE,
        "--kn",
        "1e5",
        "--ks",
        "4e4",
        "--estimates",
        "voigt",
        "--contacts-from",
        "fixtures/lmp_hooke_history/contacts.dump.gz",
        "--explain",
        "--dry-run",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    for (stage, verb) in [
        ("contact_search", "skip"),
        ("contact_list", "run "),
        ("voigt", "run "),
        ("local_fabrics", "skip"),
        ("network", "skip"),
    ] {
        let line = text
            .lines()
            .find(|l| l.split_whitespace().nth(1) == Some(stage))
            .unwrap_or_else(|| panic!("{stage} missing: {text}"));
        assert!(line.trim_start().starts_with(verb.trim()), "{line}");
    }
}

/// A scene with a wrong type fails with the scene's file and line.
#[test]
fn a_bad_scene_names_its_line() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.toml");
    std::fs::write(
        &path,
        format!(
            "[input]\ndump = \"{FIXTURE}\"\n[law]\nkind = \"linear\"\nkn = 1e5\nks = \"soft\"\n"
        ),
    )
    .unwrap();
    let out = granmod(&["run", path.to_str().unwrap()]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("bad.toml:6:"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}
