//! The front ends' hooks: a frame held in memory and analysed with
//! `app::scene::one_frame::run_packing` gives the record and the series row that
//! `app::scene::run::run` gives for the same scene (the Python module builds its `to_dict()`
//! and its Dask rows this way), and a frame read by byte offset through `io::frame_index` is
//! the frame the sequential reader reads.

use granmod::app::report::record;
use granmod::app::scene::one_frame::{GivenContacts, run_packing};
use granmod::app::scene::run::{RunOptions, run};
use granmod::app::scene::{Format, Scene};
use granmod::io::frame_index::{index_frames, read_indexed};
use granmod::plan::DataShape;
use granmod::{DetectOptions, FrameSelection, ReadOptions};
use std::path::Path;

fn scene(frames: &str, dump: &str) -> Scene {
    let text = format!(
        "[input]\ndump = \"{dump}\"\nframes = \"{frames}\"\n\n[law]\nkind = \"linear\"\nkn = 1e5\nks = 28571.428571428572\n\n[estimates]\npiecewise = false\nnetwork = true\n\n[output]\nformat = \"json\"\n"
    );
    Scene::from_toml(&text, Path::new("one_frame.toml")).expect("a valid scene")
}

fn without_timings(mut v: serde_json::Value) -> serde_json::Value {
    let t = v
        .as_object_mut()
        .and_then(|o| o.remove("timings_seconds"))
        .expect("a record has timings");
    assert!(t.as_object().is_some_and(|o| !o.is_empty()));
    v
}

#[test]
fn a_frame_in_memory_gives_the_runs_record() {
    let s = scene("last", "fixtures/lmp_triclinic/packing.dump.gz");
    let reference = run(&s, RunOptions::default()).expect("the scene runs");
    let expected = without_timings(record::run(&s, &reference).expect("a record"));
    let (index, p) = s.input.read_frame().expect("the frame");
    let plan = s.plan_for(&DataShape::of(&p));
    let searched = run_packing(&s, plan.clone(), index, p.clone(), None).expect("runs");
    assert_eq!(
        without_timings(record::run(&s, &searched).expect("a record")),
        expected
    );
    let contacts = granmod::detect(&p, &DetectOptions::default()).expect("contacts");
    let given = GivenContacts {
        source: "kd-tree".into(),
        contacts,
    };
    let handed = run_packing(&s, plan, index, p, Some(given)).expect("runs");
    assert_eq!(
        without_timings(record::run(&s, &handed).expect("a record")),
        expected
    );
    assert_eq!(handed.series, reference.series);
    assert_eq!(s.output.format, Format::Json);
}

#[test]
fn indexed_frames_of_a_trajectory_give_the_series_rows() {
    let path = "fixtures/lmp_hooke_history/trajectory.dump.gz";
    let s = scene("every:5", path);
    let reference = run(&s, RunOptions::default()).expect("the series runs");
    let index = index_frames(Path::new(path)).expect("an index");
    assert_eq!(index.frames.len(), 11);
    assert!(index.compressed);
    let first = read_indexed(&index, &index.frames[0], &ReadOptions::default()).expect("frame 0");
    let plan = s.plan_for(&DataShape::of(&first));
    let rows: Vec<_> = [0, 5, 10]
        .iter()
        .map(|&k| {
            let p = read_indexed(&index, &index.frames[k], &ReadOptions::default())
                .expect("an indexed frame");
            let seq = granmod::read_packing(
                Path::new(path),
                FrameSelection::Index(k),
                &ReadOptions::default(),
            )
            .expect("a sequential frame");
            assert_eq!(p, seq);
            run_packing(&s, plan.clone(), k, p, None)
                .expect("runs")
                .series
                .remove(0)
        })
        .collect();
    assert_eq!(rows, reference.series);
}
