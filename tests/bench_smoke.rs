//! `rockfit bench` on a tiny sample: the library pieces and the command line run end to
//! end, report consistent counts and identical results on 1 and 2 threads. No timing
//! is asserted.

use rockfit::bench::{
    build_sample, cached_sample, measure_memory, parse_yade_result, time_threads, BenchSpec,
};

#[test]
fn yade_result_line_is_parsed() {
    let text = "noise\nYADE_RESULT bodies=6996 interactions=26218->26201 steps=1000 wall_s=18.170 particle_steps_per_s=3.850e+05 contact_steps_per_s=1.443e+06\nmore";
    assert_eq!(parse_yade_result(text), Some((6996, 26218, 1000, 18.17)));
    assert_eq!(parse_yade_result("YADE_RESULT bodies=12"), None);
    assert_eq!(parse_yade_result("nothing here"), None);
}

#[test]
fn tiny_bench_runs_and_is_thread_independent() {
    let spec = BenchSpec::yade_like(200, 5);
    let w = build_sample(&spec, None).unwrap();
    let n = w.balls().len();
    assert!(n > 150 && n <= 200, "{n} balls after floater removal");
    assert!(w.num_bonds() > n, "{} bonds for {n} balls", w.num_bonds());
    let (lines, identical) = time_threads(&w, &[1, 2], 5, 30, 0.05).unwrap();
    assert_eq!(lines.len(), 2);
    assert!(identical, "1 and 2 threads ended in different states");
    for l in &lines {
        assert_eq!(l.balls, n);
        assert!(l.particle_steps_per_s > 0.0 && l.contact_steps_per_s > l.particle_steps_per_s);
        assert!(l
            .text()
            .starts_with(&format!("threads={} balls={n} bonds=", l.threads)));
    }
    let m = measure_memory(&w, 1000).unwrap();
    assert_eq!(m.balls, 1000);
    assert!(m.bonds > 1000);
    // At least position, velocity, spin, force, torque (15 f64) and radius per ball.
    assert!(
        m.snapshot_bytes > 1000 * 16 * 8,
        "{} bytes",
        m.snapshot_bytes
    );
}

#[test]
fn cache_returns_the_same_sample() {
    let spec = BenchSpec::yade_like(60, 8);
    let dir = std::env::temp_dir().join(format!("rockfit-benchcache-{}", std::process::id()));
    let (a, src_a) = cached_sample(&spec, Some(&dir)).unwrap();
    let (b, src_b) = cached_sample(&spec, Some(&dir)).unwrap();
    assert!(
        src_a.starts_with("built") && src_b.starts_with("loaded"),
        "{src_a} / {src_b}"
    );
    let k = rockfit::dem::snapshot::KIND_WORLD;
    assert_eq!(
        rockfit::dem::snapshot::to_bytes(k, &a).unwrap(),
        rockfit::dem::snapshot::to_bytes(k, &b).unwrap()
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn command_line_prints_lines_and_json() {
    let dir = std::env::temp_dir().join(format!("rockfit-benchcli-{}", std::process::id()));
    let exe = env!("CARGO_BIN_EXE_rockfit");
    let common = [
        "bench",
        "--balls",
        "80",
        "--steps",
        "10",
        "--warmup",
        "2",
        "--memory-balls",
        "500",
    ];
    // Runs the bench with the common arguments and `extra`; its standard output.
    let run = |extra: &[&str]| -> String {
        let out = std::process::Command::new(exe)
            .args(common)
            .args(extra)
            .arg("--cache")
            .arg(&dir)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8(out.stdout).unwrap()
    };
    let text = run(&[]);
    assert!(
        text.lines().any(|l| l.starts_with("threads=1 balls=")),
        "{text}"
    );
    assert!(
        text.lines().any(|l| l.starts_with("threads=2 balls=")),
        "{text}"
    );
    assert!(
        text.contains("speed-up on 2 threads") && text.contains("memory for 500 balls"),
        "{text}"
    );
    // Without --yade the anchor is the figure, labelled as quoted.
    assert!(
        text.contains("1.250e6 particle-steps/s, quoted from the engine issue"),
        "{text}"
    );
    // Alternated rounds: each round's lines, then the medians over the rounds.
    let text = run(&["--rounds", "2"]);
    assert!(
        text.contains("round 1 of 2:") && text.contains("round 2 of 2:"),
        "{text}"
    );
    assert_eq!(text.matches("threads=1 balls=").count(), 2, "{text}");
    assert!(
        text.contains("over 2 alternated rounds: rockfit 1 thread median")
            && text.contains("over 2 alternated rounds: speed-up on 2 threads median"),
        "{text}"
    );
    let v: serde_json::Value = serde_json::from_str(&run(&["--json", "--threads", "1"])).unwrap();
    assert_eq!(v["lines"].as_array().unwrap().len(), 1);
    assert!(v["lines"][0]["particle_steps_per_s"].as_f64().unwrap() > 0.0);
    assert!(v["sample_source"].as_str().unwrap().starts_with("loaded"));
    assert_eq!(v["memory"]["balls"], 500);
    let bad = std::process::Command::new(exe)
        .args([
            "bench",
            "--threads",
            "0",
            "--balls",
            "80",
            "--memory-balls",
            "0",
            "--no-cache",
        ])
        .output()
        .unwrap();
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("thread count"));
    std::fs::remove_dir_all(&dir).ok();
}
