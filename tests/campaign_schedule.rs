//! Schedules: the committed paper schedule has the paper's 29 states; bad schedules are
//! rejected with errors that name the field; fractional schedules scale with the UCS.

use rockfit::campaign::Schedule;

fn err(text: &str) -> String {
    format!("{:#}", Schedule::parse("test.json", text).unwrap_err())
}

#[test]
fn paper_schedule_has_the_papers_29_states() {
    let s = Schedule::read("experiments/paper_true_triaxial.json".as_ref()).unwrap();
    let st = s.states(1.0);
    assert_eq!(st.len(), 29);
    for (s3, n) in [(0.0, 6), (1.128, 7), (2.256, 8), (3.384, 8)] {
        let lv: Vec<_> = st
            .iter()
            .filter(|x| (x.sigma3_mpa - s3).abs() < 1e-9)
            .collect();
        assert_eq!(lv.len(), n, "σ3 = {s3}");
        // σ2 from σ3 upward in 1.128 MPa steps.
        for (j, x) in lv.iter().enumerate() {
            assert!((x.sigma2_mpa - (s3 + 1.128 * j as f64)).abs() < 1e-9);
        }
    }
    // The nine states of Fig. 20 are all in the schedule.
    let nets = s.stereonet_states(1.0);
    assert_eq!(nets.len(), 9);
    for n in &nets {
        assert!(
            st.iter().any(|x| (x.sigma3_mpa - n.sigma3_mpa).abs() < 1e-9
                && (x.sigma2_mpa - n.sigma2_mpa).abs() < 1e-9),
            "{n:?}"
        );
    }
}

#[test]
fn fractional_schedule_scales_with_the_ucs() {
    let s = Schedule::read("experiments/paper_true_triaxial_ucs_fraction.json".as_ref()).unwrap();
    assert!(s.needs_ucs());
    let a = s.states(5.64);
    let b = Schedule::read("experiments/paper_true_triaxial.json".as_ref())
        .unwrap()
        .states(1.0);
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        assert!(
            (x.sigma3_mpa - y.sigma3_mpa).abs() < 1e-6
                && (x.sigma2_mpa - y.sigma2_mpa).abs() < 1e-6
        );
    }
    assert!((s.states(10.0)[7].sigma2_mpa - 2.0 * s.states(5.0)[7].sigma2_mpa).abs() < 1e-9);
}

#[test]
fn bad_schedules_are_rejected_clearly() {
    let e = err(r#"{"name":"x","levels":[{"sigma3":1,"sigma2":[1,2]}],"sigam3":1}"#);
    assert!(e.contains("unknown field `sigam3`"), "{e}");
    let e = err(r#"{"name":"x","levels":[{"sigma3":1,"sigma2":[1,2],"step":1}]}"#);
    assert!(e.contains("unknown field `step`"), "{e}");
    let e = err(r#"{"name":"x","levels":[{"sigma3":2,"sigma2":[2,1.5]}]}"#);
    assert!(
        e.contains("levels[0]") && e.contains("sigma2[1] = 1.5 is below σ3 = 2"),
        "{e}"
    );
    let e = err(r#"{"name":"x","levels":[{"sigma3":-1,"sigma2":[0]}]}"#);
    assert!(
        e.contains("levels[0].sigma3") && e.contains("non-negative"),
        "{e}"
    );
    let e = err(r#"{"name":"x","levels":[{"sigma3":0,"sigma2":[0,-2]}]}"#);
    assert!(e.contains("sigma2[1]") && e.contains("non-negative"), "{e}");
    let e = err(r#"{"name":"x","levels":[{"sigma3":0,"sigma2_step":1}]}"#);
    assert!(e.contains("either `sigma2`"), "{e}");
    let e = err(r#"{"name":"x","levels":[{"sigma3":0,"sigma2":[0,0]}]}"#);
    assert!(
        e.contains("levels[0] gives state σ3 = 0, σ2 = 0 again"),
        "{e}"
    );
    let e = err(r#"{"name":"x","levels":[{"sigma3":0,"sigma2":[0,1]},{"sigma3":0,"sigma2":[1]}]}"#);
    assert!(
        e.contains("levels[1] gives state σ3 = 0, σ2 = 1 as levels[0] does"),
        "{e}"
    );
    let e = err(r#"{"name":"x","unit":"kpa","levels":[{"sigma3":0,"sigma2":[0]}]}"#);
    assert!(e.contains("unknown variant `kpa`"), "{e}");
    let e = err(r#"{"name":"x","levels":[]}"#);
    assert!(e.contains("`levels` is empty"), "{e}");
    let e = err(r#"{"name":"x","levels":[{"sigma3":0,"sigma2":[0]}],"stereonets":[[0,-1]]}"#);
    assert!(e.contains("stereonets[0]"), "{e}");
    // JSON syntax errors carry the line.
    let e = err("{\n\"name\": \"x\",\n\"levels\": [\n}");
    assert!(e.contains("line 4"), "{e}");
    // The file name is in every message.
    assert!(e.contains("test.json"), "{e}");
}
