//! Faults lose nothing (issue 20), through the command line as a user meets them: an output
//! that names an input is refused before any work with the input's bytes unchanged (also
//! through a symbolic link, and two outputs of one name); a trajectory cut off mid-frame keeps
//! the rows of its complete frames (the same rows, byte for byte, as the file of those frames
//! alone gives) and exits with status 3; a full disk leaves no file under the output's name and
//! says so in words; SIGTERM during a series leaves a CSV of whole rows and a summary; `--follow`
//! sees the frames another process appends.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const TRAJECTORY: &str = "fixtures/lmp_hooke_history/trajectory.dump.gz";
const PACKING: &str = "fixtures/lmp_hooke_history/packing.dump.gz";
const LAW: [&str; 4] = ["--kn", "1e5", "--ks", "4e4"];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn granmod() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_granmod"));
    c.current_dir(root());
    c
}

fn run(args: &[&str]) -> Output {
    granmod().args(args).output().expect("the binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The trajectory fixture's frames, each as its text.
fn frames() -> Vec<String> {
    let mut text = String::new();
    flate2::read::GzDecoder::new(std::fs::File::open(root().join(TRAJECTORY)).unwrap())
        .read_to_string(&mut text)
        .unwrap();
    let starts: Vec<usize> = text
        .match_indices("ITEM: TIMESTEP")
        .map(|(k, _)| k)
        .collect();
    let mut ends = starts[1..].to_vec();
    ends.push(text.len());
    starts
        .iter()
        .zip(ends)
        .map(|(&a, b)| text[a..b].to_string())
        .collect()
}

/// The files in `dir`, by name.
fn names_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// The data rows of a series CSV, each checked whole: as many cells as the header has
/// columns, every cell a number (or empty, for an estimate absent from a frame).
fn whole_rows(csv: &str) -> Vec<Vec<String>> {
    let mut lines = csv.split_inclusive('\n');
    let header = lines.next().expect("a header line");
    assert!(header.ends_with('\n'), "the header is whole");
    let ncol = header.trim_end().split(',').count();
    lines
        .map(|l| {
            assert!(l.ends_with('\n'), "a row cut short: {l:?}");
            let cells: Vec<String> = l.trim_end().split(',').map(str::to_string).collect();
            assert_eq!(cells.len(), ncol, "row {l:?}");
            for c in &cells {
                assert!(
                    c.is_empty() || c.parse::<f64>().is_ok(),
                    "cell {c:?} of {l:?}"
                );
            }
            cells
        })
        .collect()
}

#[test]
fn an_output_over_an_input_is_refused_and_the_input_keeps_its_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("in.dump.gz");
    std::fs::copy(root().join(PACKING), &input).unwrap();
    let before = std::fs::read(&input).unwrap();
    let link = dir.path().join("link.dump.gz");
    std::os::unix::fs::symlink(&input, &link).unwrap();
    let inp = input.to_str().unwrap();
    for (flag, out) in [
        ("--particles", inp),
        ("--vtu", link.to_str().unwrap()),
        (
            "--json-out",
            &format!(
                "{}/../{}/in.dump.gz",
                dir.path().display(),
                dir.path().file_name().unwrap().to_string_lossy()
            ),
        ),
    ] {
        let mut args = vec!["analyze", inp, "--estimates", "voigt", flag, out];
        args.extend(LAW);
        let o = run(&args);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{flag} {out}: {e}");
        assert!(
            e.contains("refusing to write") && e.contains(out) && e.contains(inp),
            "{e}"
        );
        assert_eq!(
            std::fs::read(&input).unwrap(),
            before,
            "{flag} changed the input"
        );
    }
    // The other commands that write files check the same way.
    for args in [
        vec!["tile", inp, "--reps", "1x1x1", "-o", inp],
        vec!["contacts", inp, "--local", link.to_str().unwrap()],
    ] {
        let o = run(&args);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains("refusing to write"), "{}", stderr(&o));
        assert_eq!(
            std::fs::read(&input).unwrap(),
            before,
            "{args:?} changed the input"
        );
    }
    // Two outputs naming one file, one of them through a path with `.` in it.
    let a = dir.path().join("a.out");
    let a2 = dir.path().join(".").join("a.out");
    let mut args = vec![
        "analyze",
        inp,
        "--estimates",
        "voigt",
        "--csv",
        a.to_str().unwrap(),
        "--json-out",
        a2.to_str().unwrap(),
    ];
    args.extend(LAW);
    let o = run(&args);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("name the same file"), "{}", stderr(&o));
    assert!(!a.exists());
    // A scene whose output is the scene file itself.
    let scene = dir.path().join("scene.toml");
    let text = format!(
        "[input]\ndump = \"{inp}\"\n[law]\nkind = \"linear\"\nkn = 1e5\nks = 4e4\n[output]\njson = \"{}\"\n",
        scene.display()
    );
    std::fs::write(&scene, &text).unwrap();
    let o = run(&["run", scene.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("scene file"), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&scene).unwrap(), text);
}

/// Analyse `dump` as a series into `dir/NAME`; the output.
fn series(dump: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "analyze",
        dump.to_str().unwrap(),
        "--frame",
        "all",
        "--estimates",
        "voigt,best-fit",
        "--series",
        out.to_str().unwrap(),
        "--quiet",
    ];
    args.extend(LAW);
    args.extend(extra);
    run(&args)
}

#[test]
fn a_truncated_last_frame_keeps_the_rows_of_the_complete_frames() {
    let f = frames();
    let dir = tempfile::tempdir().unwrap();
    // Three whole frames, then the fourth cut in the middle of a row.
    let whole: String = f[..3].concat();
    let cut = format!("{whole}{}", &f[3][..f[3].len() / 2]);
    let (complete, truncated) = (dir.path().join("three.dump"), dir.path().join("cut.dump"));
    std::fs::write(&complete, &whole).unwrap();
    std::fs::write(&truncated, &cut).unwrap();
    let reference = dir.path().join("reference.csv");
    let o = series(&complete, &reference, &[]);
    assert!(o.status.success(), "{}", stderr(&o));

    let got = dir.path().join("got.csv");
    let o = series(&truncated, &got, &[]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(3), "{e}");
    let timestep = f[3].lines().nth(1).unwrap().trim();
    assert!(
        e.contains("cut.dump:")
            && e.contains(&format!("frame 3 (timestep {timestep})"))
            && e.contains("input incomplete"),
        "{e}"
    );
    let text = std::fs::read_to_string(&got).unwrap();
    assert_eq!(text, std::fs::read_to_string(&reference).unwrap());
    assert_eq!(whole_rows(&text).len(), 3);

    // --strict: a plain error, and no series file (nor a temporary one) left behind.
    let strict = dir.path().join("strict.csv");
    let o = series(&truncated, &strict, &["--strict"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(!strict.exists());
    assert!(names_in(dir.path()).iter().all(|n| !n.ends_with(".part")));
}

#[test]
fn a_full_disk_leaves_no_file_under_the_output_name() {
    let uid = Command::new("id").arg("-u").output().map(|o| o.stdout);
    if !uid.is_ok_and(|u| u.trim_ascii() == b"0") {
        eprintln!("skipped: mounting a small tmpfs needs root");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let small = dir.path().join("small");
    std::fs::create_dir(&small).unwrap();
    let mounted = Command::new("mount")
        .args(["-t", "tmpfs", "-o", "size=64k", "tmpfs"])
        .arg(&small)
        .status();
    if !mounted.is_ok_and(|s| s.success()) {
        eprintln!("skipped: mount -t tmpfs failed (no privilege for mounts here)");
        return;
    }
    // Unmount however the test ends.
    struct Unmount(PathBuf);
    impl Drop for Unmount {
        fn drop(&mut self) {
            let _ = Command::new("umount").arg(&self.0).status();
        }
    }
    let _guard = Unmount(small.clone());
    let vtu = small.join("p.vtu");
    std::fs::write(&vtu, "an older file").unwrap();
    let mut args = vec![
        "analyze",
        PACKING,
        "--estimates",
        "voigt",
        "--vtu",
        vtu.to_str().unwrap(),
    ];
    args.extend(LAW);
    let o = run(&args);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(
        e.contains(&format!(
            "no space left on device while writing {}",
            vtu.display()
        )),
        "{e}"
    );
    assert_eq!(std::fs::read_to_string(&vtu).unwrap(), "an older file");
    assert_eq!(names_in(&small), ["p.vtu"]);
    // Without an older file, nothing at all is left under the name.
    std::fs::remove_file(&vtu).unwrap();
    let o = run(&args);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(names_in(&small).is_empty(), "{:?}", names_in(&small));
}

/// The temporary file of a streamed series `out`, once it exists.
fn part_of(out: &Path) -> Option<PathBuf> {
    let name = out.file_name()?.to_string_lossy().into_owned();
    std::fs::read_dir(out.parent()?)
        .ok()?
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .find(|p| {
            let n = p.file_name().unwrap_or_default().to_string_lossy();
            n.starts_with(&format!(".{name}.")) && n.ends_with(".part")
        })
}

#[test]
fn sigterm_during_a_series_leaves_whole_rows_and_a_summary() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("series.csv");
    // One frame at a time, each with the network solve, so the run lasts several seconds.
    let mut args = vec![
        "analyze",
        TRAJECTORY,
        "--frame",
        "all",
        "--estimates",
        "voigt,network",
        "--series",
        out.to_str().unwrap(),
        "--quiet",
    ];
    args.extend(LAW);
    let mut child = granmod()
        .args(&args)
        .env("RAYON_NUM_THREADS", "1")
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    // Wait for the first streamed row (header + one line) in the temporary file.
    loop {
        let rows = part_of(&out)
            .and_then(|p| std::fs::read_to_string(p).ok())
            .map_or(0, |t| t.lines().count());
        if rows >= 2 {
            break;
        }
        assert!(
            t0.elapsed() < Duration::from_secs(120),
            "no row after 2 minutes"
        );
        if child.try_wait().unwrap().is_some() {
            panic!("the run ended before its first row was seen");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let killed = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let o = child.wait_with_output().unwrap();
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(143), "{e}");
    let text = std::fs::read_to_string(&out).unwrap();
    let rows = whole_rows(&text);
    assert!(!rows.is_empty() && rows.len() < 11, "{} rows", rows.len());
    let frames: Vec<&str> = rows.iter().map(|r| r[0].as_str()).collect();
    let expected: Vec<String> = (0..rows.len()).map(|k| k.to_string()).collect();
    assert_eq!(frames, expected);
    assert!(
        e.contains("stopped by SIGTERM") && e.contains(&format!("{} frame(s) done", rows.len())),
        "{e}"
    );
    assert!(names_in(dir.path()).iter().all(|n| !n.ends_with(".part")));
}

#[test]
fn follow_sees_the_frames_another_process_appends() {
    let f = frames();
    let dir = tempfile::tempdir().unwrap();
    let live = dir.path().join("live.dump");
    std::fs::write(&live, &f[0]).unwrap();
    for (k, frame) in f[1..4].iter().enumerate() {
        std::fs::write(dir.path().join(format!("f{}", k + 1)), frame).unwrap();
    }
    // Frame 1 arrives in two parts, the cut inside a row; frames 2 and 3 whole; a pause
    // before each.
    let half = f[1].len() / 2;
    let script = format!(
        "sleep 1; head -c {half} f1 >> live.dump; sleep 1; tail -c +{} f1 >> live.dump; \
         sleep 1; cat f2 >> live.dump; sleep 1; cat f3 >> live.dump",
        half + 1
    );
    let mut writer = Command::new("sh")
        .args(["-c", &script])
        .current_dir(dir.path())
        .spawn()
        .unwrap();
    let out = dir.path().join("series.csv");
    let o = series(&live, &out, &["--follow", "--follow-timeout", "2.5"]);
    assert!(writer.wait().unwrap().success());
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&out).unwrap();
    let rows = whole_rows(&text);
    let timesteps: Vec<&str> = rows.iter().map(|r| r[1].as_str()).collect();
    let expected: Vec<&str> = f[..4]
        .iter()
        .map(|t| t.lines().nth(1).unwrap().trim())
        .collect();
    assert_eq!(timesteps, expected);
    // The same rows as the four frames read from a finished file.
    let whole = dir.path().join("whole.dump");
    std::fs::write(&whole, f[..4].concat()).unwrap();
    let reference = dir.path().join("reference.csv");
    assert!(series(&whole, &reference, &[]).status.success());
    assert_eq!(text, std::fs::read_to_string(&reference).unwrap());
}
