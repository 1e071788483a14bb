//! The zenoh bridge on loopback: lockstep coupling equal to the in-process library, exactly-once
//! steps, refusals, credentials and access control, faults on either side.

use gsa::absorber::Absorber;
use gsa::bridge::protocol::StepRequest;
use gsa::bridge::{Bridge, BridgeConfig, Client, local_config};
use gsa::config::{AbsorberConfig, StructureConfig};
use gsa::structure::Structure;
use std::collections::BTreeMap;
use std::path::Path;
use std::time::{Duration, Instant};

const SMALL: &[(&str, f64)] = &[("slice_length", 0.006), ("initial_angle", 0.1)];

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

fn endpoint(port: u16) -> String {
    format!("tcp/127.0.0.1:{port}")
}

fn config(instances: &[(&str, &[(&str, f64)])]) -> BridgeConfig {
    BridgeConfig {
        instance: instances
            .iter()
            .map(|(id, p)| gsa::bridge::config::InstanceConfig {
                absorber_file: None,
                id: id.to_string(),
                parameters: p
                    .iter()
                    .map(|(k, v)| (k.to_string(), *v))
                    .collect::<BTreeMap<_, _>>(),
            })
            .collect(),
        ..BridgeConfig::default()
    }
}

fn quiet() -> gsa::bridge::server::Log {
    std::sync::Arc::new(|_: &str| {})
}

/// A bridge on a fresh loopback port, peer mode.
fn serve(instances: &[(&str, &[(&str, f64)])]) -> (Bridge, u16) {
    let port = free_port();
    let z = local_config(&[&endpoint(port)], &[]).unwrap();
    (Bridge::start(&config(instances), z, quiet()).unwrap(), port)
}

fn client(port: u16, id: &str) -> Client {
    let z = local_config(&[], &[&endpoint(port)]).unwrap();
    Client::connect(z, "gsa", id, Duration::from_secs(20)).unwrap()
}

fn small_config() -> AbsorberConfig {
    let mut c = AbsorberConfig::default();
    c.charge.fill_level = Some(0.01);
    c.charge.slice_length_m = Some(0.006);
    c.initial.angle_rad = 0.1;
    c
}

/// The lab prototype's strip released from 20 mm, stepped in this process, with the absorber
/// behind `step(seq, t, a_x) -> F_x`. Returns (x, F) per step.
fn couple(n: u64, h: f64, mut step: impl FnMut(u64, f64, f64) -> f64) -> Vec<[f64; 2]> {
    let mut s = Structure::new(&StructureConfig::default()).unwrap();
    s.set_initial_displacement(0.02);
    let mut f = 0.0;
    (0..n)
        .map(|k| {
            let t = k as f64 * h;
            f = step(k + 1, t, s.floor_acceleration(f));
            s.step(h, 0.0, 0.0, f);
            [s.floor_displacement(), f]
        })
        .collect()
}

fn in_process(n: u64, h: f64) -> Vec<[f64; 2]> {
    let mut a = Absorber::new(&small_config()).unwrap();
    let mut s = Structure::new(&StructureConfig::default()).unwrap();
    s.set_initial_displacement(0.02);
    let mut out = Vec::new();
    gsa::coupling::run(&mut s, Some(&mut a), &|_| 0.0, h, n as f64 * h, |p, _| {
        out.push([p.floor_displacement_m, p.absorber.f_x_n]);
        true
    })
    .unwrap();
    out.remove(0);
    out
}

fn step_req(seq: u64, t: f64, a_x: f64) -> StepRequest {
    StepRequest {
        seq,
        t,
        dt: 1e-3,
        a_x,
        a_y: 0.0,
        ..StepRequest::default()
    }
}

fn bits(v: &[[f64; 2]]) -> Vec<[u64; 2]> {
    v.iter().map(|p| [p[0].to_bits(), p[1].to_bits()]).collect()
}

#[test]
fn a_building_coupled_through_the_bridge_matches_the_library_bit_for_bit() {
    let (bridge, port) = serve(&[("roof", SMALL)]);
    let c = client(port, "roof");
    let h = 1e-3;
    let via = couple(200, h, |seq, t, a| {
        c.step(&step_req(seq, t, a)).unwrap().outputs[0]
    });
    let lib = in_process(200, h);
    assert_eq!(bits(&via), bits(&lib));
    assert!(lib.last().unwrap()[1].abs() > 1e-3);
    let info = c.info().unwrap();
    assert_eq!(info["next_seq"], 201);
    assert_eq!(info["outputs"][0]["name"], "F_x");
    bridge.stop().unwrap();
}

/// An instance with `snapshots_s` writes its snapshots and maps under `bridge.snapshots_dir`
/// while its forces stay those of the library.
#[test]
fn an_instance_with_snapshots_writes_them_under_the_bridge_folder_and_keeps_its_results() {
    let root = Path::new(env!("CARGO_TARGET_TMPDIR")).join("bridge-snapshots");
    let _ = std::fs::remove_dir_all(&root);
    std::fs::create_dir_all(&root).unwrap();
    let seen: Vec<(&str, f64)> = SMALL.iter().copied().chain([("snapshots_s", 0.01)]).collect();
    let mut cfg = config(&[("roof", &seen)]);
    cfg.bridge.snapshots_dir = root.clone();
    let port = free_port();
    let z = local_config(&[&endpoint(port)], &[]).unwrap();
    let bridge = Bridge::start(&cfg, z, quiet()).unwrap();
    let c = client(port, "roof");
    let h = 1e-3;
    let via = couple(50, h, |seq, t, a| c.step(&step_req(seq, t, a)).unwrap().outputs[0]);
    assert_eq!(bits(&via), bits(&in_process(50, h)), "snapshots changed the results");
    bridge.stop().unwrap();
    let dir = root.join("roof.snapshots");
    let pvd = std::fs::read_to_string(dir.join("snapshots.pvd")).unwrap();
    // t = 0 and every 0.01 s to 0.05 s.
    assert_eq!(pvd.matches("part=\"0\"").count(), 6, "{pvd}");
    assert!(dir.join("dissipation_map.csv").exists() && dir.join("dissipation_rate.csv").exists());
}

#[test]
fn a_tilting_floor_through_the_bridge_matches_the_library_bit_for_bit() {
    let (bridge, port) = serve(&[("roof", SMALL)]);
    let c = client(port, "roof");
    let info = c.info().unwrap();
    let at = |name: &str| {
        info["outputs"]
            .as_array()
            .unwrap()
            .iter()
            .position(|o| o["name"] == name)
            .unwrap()
    };
    let (ix, iy, im) = (at("F_x"), at("F_y"), at("M_z"));
    let mut a = Absorber::new(&small_config()).unwrap();
    let (h, w) = (1e-3, 2.0 * std::f64::consts::PI * 0.6);
    for k in 0..100u64 {
        let t = k as f64 * h;
        let (sn, cs) = (w * t).sin_cos();
        let req = StepRequest {
            theta: 0.1 * sn,
            theta_dot: 0.1 * w * cs,
            theta_ddot: -0.1 * w * w * sn,
            ..step_req(k + 1, t, 0.5 * cs)
        };
        // 64 bytes with the rotation; the library holds theta_ddot over the step too.
        assert_eq!(req.encode().len(), 64);
        let r = c.step(&req).unwrap();
        let o = a
            .step(
                h,
                &gsa::absorber::Input {
                    a_x: req.a_x,
                    theta: req.theta,
                    theta_dot: req.theta_dot,
                    theta_ddot: req.theta_ddot,
                    ..Default::default()
                },
            )
            .unwrap();
        let got = [r.outputs[ix], r.outputs[iy], r.outputs[im]].map(f64::to_bits);
        assert_eq!(got, [o.f_x_n, o.f_y_n, o.m_z_n_m].map(f64::to_bits), "step {k}");
    }
    assert!(a.state().s.abs() > 1e-5, "the tilt moved the container");
    // A level request still goes out in the 40-byte layout.
    assert_eq!(step_req(101, 0.1, 0.0).encode().len(), 40);
    bridge.stop().unwrap();
}

#[test]
fn a_repeated_seq_is_answered_without_stepping_and_a_gap_is_refused() {
    let (_bridge, port) = serve(&[("roof", SMALL)]);
    let c = client(port, "roof");
    let r1 = c.step(&step_req(1, 0.0, 0.2)).unwrap();
    let r2 = c.step(&step_req(2, 1e-3, 0.3)).unwrap();
    // The same request again (a retry after a lost reply): the same reply, no second step.
    let again = c.step(&step_req(2, 1e-3, 0.3)).unwrap();
    assert_eq!(again, r2);
    assert_eq!(c.info().unwrap()["next_seq"], 3);
    assert_ne!(r1.outputs, r2.outputs);
    let e = c.step(&step_req(5, 2e-3, 0.3)).unwrap_err().to_string();
    assert!(e.contains("expected seq 3"), "{e}");
    let e = c.step(&step_req(1, 0.0, 0.2)).unwrap_err().to_string();
    assert!(e.contains("expected seq 3"), "{e}");
    let e = c.step(&step_req(2, 1e-3, 0.9)).unwrap_err().to_string();
    assert!(e.contains("already stepped with other inputs"), "{e}");
    // A restart from a saved state reproduces the trajectory.
    let (seq, state) = c.save().unwrap();
    assert_eq!(seq, 3);
    let run = |c: &Client| -> Vec<Vec<f64>> {
        (3..40u64)
            .map(|k| {
                c.step(&step_req(
                    k,
                    (k - 1) as f64 * 1e-3,
                    0.5 * (k as f64 * 0.1).sin(),
                ))
                .unwrap()
                .outputs
            })
            .collect()
    };
    let first = run(&c);
    assert_eq!(c.restore(seq, &state).unwrap(), 3);
    let second = run(&c);
    assert_eq!(first, second);
    // Reset: back to seq 1 and time 0.
    assert_eq!(c.reset().unwrap(), 1);
    assert_eq!(c.step(&step_req(1, 0.0, 0.2)).unwrap(), r1);
}

#[test]
fn malformed_and_non_finite_inputs_get_error_replies_and_the_bridge_serves_on() {
    let (_bridge, port) = serve(&[("roof", &[("fill_level", 0.0)])]);
    let c = client(port, "roof");
    let refused = |r: gsa::error::Result<gsa::bridge::protocol::StepReply>, needle: &str| {
        let e = r.unwrap_err().to_string();
        assert!(
            e.contains("refused") && e.contains(needle),
            "expected a refusal about {needle:?}: {e}"
        );
    };
    refused(c.step_raw(vec![1, 2, 3]), "malformed step request");
    refused(c.step_raw(vec![0; 39]), "malformed step request");
    refused(c.step_raw(vec![0; 48]), "malformed step request");
    refused(
        c.step(&StepRequest {
            theta: 0.7,
            ..step_req(1, 0.0, 0.0)
        }),
        "theta",
    );
    refused(
        c.step(&StepRequest {
            theta_dot: f64::NAN,
            ..step_req(1, 0.0, 0.0)
        }),
        "theta_dot",
    );
    refused(c.step(&step_req(1, 0.0, f64::NAN)), "a_x");
    refused(c.step(&step_req(1, 0.0, f64::INFINITY)), "a_x");
    refused(
        c.step(&StepRequest {
            a_y: f64::NEG_INFINITY,
            ..step_req(1, 0.0, 0.0)
        }),
        "a_y",
    );
    refused(c.step(&step_req(1, 0.0, 1e9)), "a_x");
    refused(
        c.step(&StepRequest {
            dt: 0.0,
            ..step_req(1, 0.0, 0.1)
        }),
        "communicationStepSize",
    );
    refused(
        c.step(&StepRequest {
            dt: f64::NAN,
            ..step_req(1, 0.0, 0.1)
        }),
        "communicationStepSize",
    );
    refused(
        c.step(&step_req(1, 0.5, 0.1)),
        "differs from the slave's time",
    );
    let bad_state = c.restore(1, b"not a state");
    assert!(
        bad_state
            .unwrap_err()
            .to_string()
            .contains("state not restored")
    );
    // Nothing of that stepped: seq 1 is still next, and it works.
    let r = c.step(&step_req(1, 0.0, 0.1)).unwrap();
    assert_eq!((r.seq, r.t_end), (1, 1e-3));
    assert!(r.outputs.iter().all(|x| x.is_finite()));
}

fn example_zenoh(file: &str, listen: Option<u16>, connect: Option<u16>) -> zenoh::Config {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut z = zenoh::Config::from_file(root.join("examples/bridge").join(file)).unwrap();
    let dict = root.join("examples/bridge/credentials.txt");
    if listen.is_some() {
        z.insert_json5(
            "transport/auth/usrpwd/dictionary_file",
            &format!("{:?}", dict.display().to_string()),
        )
        .unwrap();
    }
    let list = |p: Option<u16>| {
        serde_json::to_string(&p.map(endpoint).into_iter().collect::<Vec<_>>()).unwrap()
    };
    z.insert_json5("listen/endpoints", &list(listen)).unwrap();
    z.insert_json5("connect/endpoints", &list(connect)).unwrap();
    z
}

fn client_as(port: u16, id: &str, user: Option<(&str, &str)>) -> gsa::error::Result<Client> {
    let mut z = example_zenoh("usrpwd_client.json5", None, Some(port));
    match user {
        Some((u, p)) => {
            z.insert_json5("transport/auth/usrpwd/user", &format!("{u:?}"))
                .unwrap();
            z.insert_json5("transport/auth/usrpwd/password", &format!("{p:?}"))
                .unwrap();
        }
        None => z.insert_json5("transport/auth/usrpwd", "{}").unwrap(),
    }
    Client::connect(z, "gsa", id, Duration::from_secs(3))
}

fn can_step(c: gsa::error::Result<Client>) -> bool {
    c.and_then(|c| c.step(&step_req(1, 0.0, 0.0))).is_ok()
}

#[test]
fn only_clients_with_the_right_credentials_and_permissions_can_step() {
    let empty: &[(&str, f64)] = &[("fill_level", 0.0)];
    // User and password.
    let port = free_port();
    let _b = Bridge::start(
        &config(&[("roof", empty)]),
        example_zenoh("usrpwd_bridge.json5", Some(port), None),
        quiet(),
    )
    .unwrap();
    assert!(
        !can_step(client_as(port, "roof", Some(("alice", "wrong")))),
        "wrong password stepped"
    );
    assert!(
        !can_step(client_as(port, "roof", Some(("mallory", "x")))),
        "unknown user stepped"
    );
    assert!(
        !can_step(client_as(port, "roof", None)),
        "anonymous client stepped"
    );
    assert!(
        can_step(client_as(port, "roof", Some(("alice", "alice-secret")))),
        "alice could not step"
    );

    // Access control: alice may step `roof` only; bob, authenticated, nothing.
    let port = free_port();
    let _b = Bridge::start(
        &config(&[("roof", empty), ("lobby", empty)]),
        example_zenoh("acl_bridge.json5", Some(port), None),
        quiet(),
    )
    .unwrap();
    assert!(
        can_step(client_as(port, "roof", Some(("alice", "alice-secret")))),
        "alice could not step roof"
    );
    assert!(
        !can_step(client_as(port, "lobby", Some(("alice", "alice-secret")))),
        "alice stepped lobby"
    );
    assert!(
        !can_step(client_as(port, "roof", Some(("bob", "bob-secret")))),
        "bob stepped roof"
    );
}

#[test]
fn a_client_whose_bridge_is_gone_gets_a_clear_error_within_its_timeout() {
    let (bridge, port) = serve(&[("roof", &[("fill_level", 0.0)])]);
    let z = local_config(&[], &[&endpoint(port)]).unwrap();
    let c = Client::connect(z, "gsa", "roof", Duration::from_secs(2)).unwrap();
    assert!(c.alive().unwrap());
    c.step(&step_req(1, 0.0, 0.0)).unwrap();
    bridge.stop().unwrap();
    let t0 = Instant::now();
    let e = c.step(&step_req(2, 1e-3, 0.0)).unwrap_err().to_string();
    let waited = t0.elapsed();
    assert!(e.contains("no reply within"), "{e}");
    assert!(waited < Duration::from_secs(4), "waited {waited:?}");
    assert!(
        !c.alive().unwrap(),
        "the liveliness token outlived the bridge"
    );
}

/// The killed client of the test below: couples the strip through the bridge, writing a
/// checkpoint (seq done, building state, force) after every step, until it is killed.
fn killed_client(port: u16, checkpoint: &Path) {
    let c = client(port, "roof");
    let mut s = Structure::new(&StructureConfig::default()).unwrap();
    s.set_initial_displacement(0.02);
    let (h, mut f) = (1e-3, 0.0);
    for k in 0..u64::MAX {
        let t = k as f64 * h;
        f = c
            .step(&step_req(k + 1, t, s.floor_acceleration(f)))
            .unwrap()
            .outputs[0];
        s.step(h, 0.0, 0.0, f);
        let cp = serde_json::json!({ "seq": k + 1, "state": s.state(), "f": f });
        std::fs::write(checkpoint.with_extension("tmp"), cp.to_string()).unwrap();
        std::fs::rename(checkpoint.with_extension("tmp"), checkpoint).unwrap();
        if k == 60 {
            eprintln!("CHILD AT 60");
        }
    }
}

#[test]
fn a_client_killed_mid_run_is_resumed_by_a_new_one_and_the_run_matches() {
    if let Some(port) = std::env::var_os("GSA_BRIDGE_CHILD_PORT") {
        let port: u16 = port.to_str().unwrap().parse().unwrap();
        killed_client(
            port,
            Path::new(&std::env::var_os("GSA_BRIDGE_CHECKPOINT").unwrap()),
        );
        return;
    }
    let (_bridge, port) = serve(&[("roof", SMALL)]);
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("bridge-kill");
    std::fs::create_dir_all(&dir).unwrap();
    let checkpoint = dir.join("checkpoint.json");
    let _ = std::fs::remove_file(&checkpoint);
    let mut child = std::process::Command::new(std::env::current_exe().unwrap())
        .args([
            "--exact",
            "bridge::a_client_killed_mid_run_is_resumed_by_a_new_one_and_the_run_matches",
            "--nocapture",
        ])
        .env("GSA_BRIDGE_CHILD_PORT", port.to_string())
        .env("GSA_BRIDGE_CHECKPOINT", &checkpoint)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Kill it (SIGKILL, no goodbye) once it is well into the run.
    let t0 = Instant::now();
    loop {
        let seq = std::fs::read_to_string(&checkpoint)
            .ok()
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
            .and_then(|v| v["seq"].as_u64());
        if seq.is_some_and(|s| s >= 60) {
            break;
        }
        assert!(
            t0.elapsed() < Duration::from_secs(120),
            "the child client did not get going"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    // A new client resumes from the checkpoint; if the bridge had stepped once more than the
    // checkpoint records, the repeated seq is answered from the cache, not stepped again.
    let cp: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&checkpoint).unwrap()).unwrap();
    let done = cp["seq"].as_u64().unwrap();
    let mut s = Structure::new(&StructureConfig::default()).unwrap();
    s.set_state(serde_json::from_value(cp["state"].clone()).unwrap());
    let mut f = cp["f"].as_f64().unwrap();
    let c = client(port, "roof");
    let next = c.info().unwrap()["next_seq"].as_u64().unwrap();
    assert!(
        next == done + 1 || next == done + 2,
        "bridge at seq {next}, checkpoint at {done}"
    );
    let h = 1e-3;
    let mut resumed = Vec::new();
    for k in done..200 {
        f = c
            .step(&step_req(k + 1, k as f64 * h, s.floor_acceleration(f)))
            .unwrap()
            .outputs[0];
        s.step(h, 0.0, 0.0, f);
        resumed.push([s.floor_displacement(), f]);
    }
    let lib = in_process(200, h);
    assert_eq!(bits(&resumed), bits(&lib[done as usize..]));
}

fn tls_config(file: &str, certs: &Path, port: u16, listen: bool) -> zenoh::Config {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut z = zenoh::Config::from_file(root.join("examples/bridge").join(file)).unwrap();
    let e = format!("[\"tls/localhost:{port}\"]");
    z.insert_json5(
        if listen {
            "listen/endpoints"
        } else {
            "connect/endpoints"
        },
        &e,
    )
    .unwrap();
    z.insert_json5(
        if listen {
            "connect/endpoints"
        } else {
            "listen/endpoints"
        },
        "[]",
    )
    .unwrap();
    for k in [
        "root_ca_certificate",
        "listen_certificate",
        "listen_private_key",
        "connect_certificate",
        "connect_private_key",
    ] {
        let key = format!("transport/link/tls/{k}");
        if let Ok(v) = z.get_json(&key)
            && let Ok(Some(p)) = serde_json::from_str::<Option<String>>(&v)
        {
            let file = Path::new(&p).file_name().unwrap();
            z.insert_json5(
                &key,
                &format!("{:?}", certs.join(file).display().to_string()),
            )
            .unwrap();
        }
    }
    z
}

fn certs(name: &str, cn: &str) -> std::path::PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("certs")
        .join(name);
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/bridge/make_certs.sh");
    let st = std::process::Command::new("bash")
        .arg(script)
        .arg(&dir)
        .arg(cn)
        .status()
        .unwrap();
    assert!(st.success(), "make_certs.sh (openssl) failed");
    dir
}

#[test]
fn over_tls_only_clients_with_a_certificate_of_the_ca_can_step() {
    let good = certs("good", "alice");
    let other = certs("other-ca", "mallory");
    let port = free_port();
    let _b = Bridge::start(
        &config(&[("roof", &[("fill_level", 0.0)])]),
        tls_config("tls_bridge.json5", &good, port, true),
        quiet(),
    )
    .unwrap();
    let connect = |z: zenoh::Config| Client::connect(z, "gsa", "roof", Duration::from_secs(3));
    assert!(
        can_step(connect(tls_config("tls_client.json5", &good, port, false))),
        "a client of the CA could not step"
    );
    // Trusting the bridge's CA but presenting a certificate of another CA.
    let mut foreign = tls_config("tls_client.json5", &other, port, false);
    foreign
        .insert_json5(
            "transport/link/tls/root_ca_certificate",
            &format!("{:?}", good.join("ca.pem").display().to_string()),
        )
        .unwrap();
    assert!(
        !can_step(connect(foreign)),
        "a client with another CA's certificate stepped"
    );
    let mut anonymous = tls_config("tls_client.json5", &good, port, false);
    anonymous
        .insert_json5("transport/link/tls/connect_certificate", "null")
        .unwrap();
    anonymous
        .insert_json5("transport/link/tls/connect_private_key", "null")
        .unwrap();
    assert!(
        !can_step(connect(anonymous)),
        "a client without a certificate stepped"
    );
}

#[test]
fn the_python_client_couples_a_building_to_the_same_trajectory() {
    let (_bridge, port) = serve(&[("roof", SMALL)]);
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("bridge-python.csv");
    crate::fmi::python(
        "bridge_couple.py",
        &[
            crate::fmi::fmus().to_str().unwrap(),
            &endpoint(port),
            "roof",
            "200",
            out.to_str().unwrap(),
        ],
    );
    let rows: Vec<[f64; 2]> = std::fs::read_to_string(&out)
        .unwrap()
        .lines()
        .map(|l| {
            let mut it = l.split(',').map(|x| x.parse::<f64>().unwrap());
            [it.next().unwrap(), it.next().unwrap()]
        })
        .collect();
    let lib = in_process(200, 1e-3);
    assert_eq!(rows.len(), lib.len());
    // The FMU's modal damping matrix and the SDOF's c = 2 zeta sqrt(k m) agree to rounding.
    let (xs, fs) = (0.02, lib.iter().map(|p| p[1].abs()).fold(0.0, f64::max));
    let mut worst = [0.0f64; 2];
    for (k, (p, l)) in rows.iter().zip(&lib).enumerate() {
        worst = [
            worst[0].max((p[0] - l[0]).abs() / xs),
            worst[1].max((p[1] - l[1]).abs() / fs),
        ];
        assert!(
            worst[0] < 1e-9 && worst[1] < 1e-6,
            "step {k}: {p:?} vs {l:?}"
        );
    }
    eprintln!("python client vs in process, worst relative difference in x and F: {worst:?}");
}

#[test]
fn the_python_client_steps_a_tilting_floor_as_the_library_does() {
    let (_bridge, port) = serve(&[("roof", SMALL)]);
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("bridge-python-tilt.csv");
    crate::fmi::python(
        "bridge_tilt.py",
        &[&endpoint(port), "roof", "100", out.to_str().unwrap()],
    );
    let rows: Vec<Vec<f64>> = std::fs::read_to_string(&out)
        .unwrap()
        .lines()
        .map(|l| l.split(',').map(|x| x.parse::<f64>().unwrap()).collect())
        .collect();
    let mut a = Absorber::new(&small_config()).unwrap();
    assert_eq!(rows.len(), 100);
    for (k, r) in rows.iter().enumerate() {
        let o = a
            .step(
                1e-3,
                &gsa::absorber::Input {
                    a_x: r[0],
                    theta: r[1],
                    theta_dot: r[2],
                    theta_ddot: r[3],
                    ..Default::default()
                },
            )
            .unwrap();
        assert_eq!(
            [r[4], r[5]].map(f64::to_bits),
            [o.f_x_n, o.m_z_n_m].map(f64::to_bits),
            "step {k}"
        );
    }
    assert!(rows.iter().any(|r| r[5].abs() > 1e-3), "the moment acts");
}

#[test]
fn telemetry_is_published_every_n_steps() {
    let (_bridge, port) = serve(&[("roof", &[("fill_level", 0.0)])]);
    let z = local_config(&[], &[&endpoint(port)]).unwrap();
    let session = zenoh::Wait::wait(zenoh::open(z)).unwrap();
    let sub = zenoh::Wait::wait(session.declare_subscriber("gsa/roof/telemetry")).unwrap();
    std::thread::sleep(Duration::from_millis(300)); // let the subscription reach the bridge
    let c = client(port, "roof");
    for k in 1..=30u64 {
        c.step(&step_req(k, (k - 1) as f64 * 1e-3, 0.1)).unwrap();
    }
    let mut seqs = Vec::new();
    while let Ok(Some(s)) = sub.recv_timeout(Duration::from_secs(2)) {
        seqs.push(
            gsa::bridge::protocol::StepReply::decode(s.payload())
                .unwrap()
                .seq,
        );
        if seqs.len() == 3 {
            break;
        }
    }
    assert_eq!(seqs, [10, 20, 30]);
}

#[test]
fn absorber_files_of_the_cli_become_table_parameters_and_back() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for f in [
        "lab_prototype_1pct.toml",
        "lab_prototype_empty.toml",
        "el_centro_5storey.toml",
    ] {
        let inst = gsa::bridge::config::InstanceConfig {
            id: "x".into(),
            absorber_file: Some(root.join("examples").join(f).display().to_string()),
            ..Default::default()
        };
        let params = inst.resolved().unwrap_or_else(|e| panic!("{f}: {e}"));
        let mut values = gsa::variables::absorber::MODEL.start_values();
        for (k, v) in &params {
            values[gsa::variables::absorber::MODEL.index(k)] = *v;
        }
        let back = gsa::cosim::absorber_config(&values);
        #[derive(serde::Deserialize)]
        struct W {
            absorber: AbsorberConfig,
        }
        let mut cfg =
            gsa::jobs::read_toml::<W>(&root.join("examples").join(f).display().to_string())
                .unwrap()
                .absorber;
        if cfg.charge.charge_mass_kg.is_none() {
            cfg.charge.fill_level.get_or_insert(0.01);
        }
        assert_eq!(back, cfg, "{f}");
    }
    // What the co-simulation model does not have is named.
    let inst = gsa::bridge::config::InstanceConfig {
        id: "x".into(),
        absorber_file: Some(
            root.join("examples/rolldown_35deg.toml")
                .display()
                .to_string(),
        ),
        ..Default::default()
    };
    let e = inst.resolved().unwrap_err().to_string();
    assert!(e.contains("track.kind"), "{e}");
}

#[test]
fn gsa_bridge_stops_cleanly_on_sigterm() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("bridge-sigterm");
    std::fs::create_dir_all(&dir).unwrap();
    let toml = dir.join("bridge.toml");
    std::fs::write(
        &toml,
        "[[instance]]\nid = \"roof\"\nparameters = { fill_level = 0.0 }\n",
    )
    .unwrap();
    let port = free_port();
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_gsa"))
        .args(["bridge", "--config"])
        .arg(&toml)
        .args(["--listen", &endpoint(port)])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let z = local_config(&[], &[&endpoint(port)]).unwrap();
    let c = Client::connect(z, "gsa", "roof", Duration::from_secs(2)).unwrap();
    let t0 = Instant::now();
    while c.info().is_err() {
        assert!(
            t0.elapsed() < Duration::from_secs(60),
            "the bridge did not come up"
        );
    }
    c.step(&step_req(1, 0.0, 0.1)).unwrap();
    let st = std::process::Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(st.success());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "exit {:?}: {err}", out.status);
    assert!(err.contains("stopped"), "{err}");
    assert!(!c.alive().unwrap());
}

/// (next seq, info JSON, state bytes) of an instance: what must not move when a request is
/// refused.
fn snapshot_of(c: &Client) -> (u64, serde_json::Value, Vec<u8>) {
    let (seq, state) = c.save().unwrap();
    let info = c.info().unwrap();
    (seq, info, state)
}

fn leb128(mut n: u64) -> Vec<u8> {
    let mut out = Vec::new();
    loop {
        let b = (n & 0x7f) as u8;
        n >>= 7;
        if n == 0 {
            out.push(b);
            return out;
        }
        out.push(b | 0x80);
    }
}

#[test]
fn hostile_payloads_are_refused_and_leave_bridge_and_instance_untouched() {
    let (_bridge, port) = serve(&[("roof", &[("fill_level", 0.0)])]);
    let c = client(port, "roof");
    for k in 1..=3 {
        c.step(&step_req(k, (k - 1) as f64 * 1e-3, 0.2)).unwrap();
    }
    let before = snapshot_of(&c);
    let (_, good_state) = c.save().unwrap();
    let seq1 = 1u64.to_le_bytes().to_vec();
    let cat = |parts: &[&[u8]]| parts.concat();
    let cases: Vec<(&str, &str, Vec<u8>, &str)> = vec![
        // 17 bytes: a seq and a count near 2^63: nothing may be allocated for it.
        ("state", "17-byte huge count", cat(&[&seq1, &leb128(1 << 63)]), "claims"),
        ("state", "count past the cap", cat(&[&seq1, &leb128(1 << 40), &[0; 8]]), "claims"),
        (
            "state",
            "truncated list",
            cat(&[&seq1, &leb128(1000), &[7u8; 999]]),
            "the bytes hold 999",
        ),
        ("state", "list without its count", seq1.clone(), "needs 1 bytes"),
        ("state", "count of 11 LEB128 bytes", cat(&[&seq1, &[0x80; 11]]), "longer than 10"),
        (
            "state",
            "trailing bytes",
            cat(&[&seq1, &leb128(good_state.len() as u64), &good_state, &[0]]),
            "1 trailing bytes",
        ),
        ("state", "not a state", cat(&[&seq1, &leb128(5), b"hello"]), "not a gsa state"),
        (
            "state",
            "a state cut short",
            cat(&[&seq1, &leb128(40), &good_state[..40]]),
            "state not restored",
        ),
        ("step", "41 bytes", vec![0; 41], "(41 bytes)"),
        ("step", "39 bytes", vec![0; 39], "(39 bytes)"),
        ("step", "65 bytes", vec![0; 65], "(65 bytes)"),
    ];
    for (what, label, payload, needle) in cases {
        let e = c.raw(what, Some(payload)).unwrap_err().to_string();
        assert!(e.contains("refused") && e.contains(needle), "{label}: {e}");
    }
    let after = snapshot_of(&c);
    assert_eq!(before.0, after.0, "next_seq moved");
    assert_eq!(before.1, after.1, "info moved");
    assert!(before.2 == after.2, "the state changed bit-wise");
    // And it still serves: seq 4 steps.
    assert_eq!(c.step(&step_req(4, 3e-3, 0.2)).unwrap().seq, 4);
}

#[test]
fn a_refused_step_changes_nothing_inputs_included() {
    let (_bridge, port) = serve(&[("roof", &[("fill_level", 0.0)])]);
    let c = client(port, "roof");
    c.step(&step_req(1, 0.0, 0.3)).unwrap();
    let before = snapshot_of(&c);
    // Right seq, wrong time: refused after the inputs were read.
    let e = c.step(&step_req(2, 0.5, 5.0)).unwrap_err().to_string();
    assert!(e.contains("differs from the slave's time"), "{e}");
    let e = c
        .step(&StepRequest {
            dt: -1.0,
            ..step_req(2, 1e-3, 5.0)
        })
        .unwrap_err()
        .to_string();
    assert!(e.contains("communicationStepSize"), "{e}");
    let after = snapshot_of(&c);
    let a_x = |info: &serde_json::Value| {
        info["inputs"]
            .as_array()
            .unwrap()
            .iter()
            .find(|v| v["name"] == "a_x")
            .unwrap()["value"]
            .as_f64()
            .unwrap()
    };
    assert_eq!(a_x(&after.1), 0.3, "the refused step left its a_x behind");
    assert!(before == after, "a refused step changed the instance");
}

#[test]
fn wildcards_are_refused_for_step_reset_state_and_replies_carry_each_instance_key() {
    let empty: &[(&str, f64)] = &[("fill_level", 0.0)];
    let (_bridge, port) = serve(&[("roof", empty), ("base", empty)]);
    let s = zenoh::Wait::wait(zenoh::open(local_config(&[], &[&endpoint(port)]).unwrap())).unwrap();
    let get = |k: &str, payload: Option<Vec<u8>>| {
        let mut g = s.get(k).timeout(Duration::from_secs(5));
        if let Some(p) = payload {
            g = g.payload(p);
        }
        let rx = zenoh::Wait::wait(g).unwrap();
        let mut out = Vec::new();
        while let Ok(r) = rx.recv() {
            out.push(match r.result() {
                Ok(sample) => Ok(sample.key_expr().as_str().to_string()),
                Err(e) => Err(gsa::bridge::protocol::read_text(e.payload(), "error").unwrap()),
            });
        }
        out
    };
    let mut keys: Vec<String> = get("gsa/*/info", None).into_iter().map(|r| r.unwrap()).collect();
    keys.sort();
    assert_eq!(keys, ["gsa/base/info", "gsa/roof/info"]);
    let step = step_req(1, 0.0, 0.1).encode().to_bytes().into_owned();
    for (k, p) in [
        ("gsa/*/step", Some(step)),
        ("gsa/*/reset", None),
        ("gsa/*/state", None),
    ] {
        let replies = get(k, p);
        assert!(!replies.is_empty(), "{k}: no reply");
        for r in replies {
            let e = r.expect_err(&format!("{k} was answered"));
            assert!(e.contains("must name one instance exactly"), "{k}: {e}");
        }
    }
    // Nothing stepped: both instances still expect seq 1.
    for id in ["roof", "base"] {
        assert_eq!(client(port, id).info().unwrap()["next_seq"], 1);
    }
}

#[test]
fn a_full_queue_refuses_at_once_and_the_instance_serves_on() {
    let mut cfg = config(&[("roof", &[("slice_length", 0.006), ("fill_level", 0.02)])]);
    cfg.bridge.queue_capacity = 1;
    let port = free_port();
    let z = local_config(&[&endpoint(port)], &[]).unwrap();
    let _b = Bridge::start(&cfg, z, quiet()).unwrap();
    let s = zenoh::Wait::wait(zenoh::open(local_config(&[], &[&endpoint(port)]).unwrap())).unwrap();
    // A reset keeps the worker settling the charge while the other requests arrive.
    let mut pending = vec![zenoh::Wait::wait(s.get("gsa/roof/reset").timeout(Duration::from_secs(60))).unwrap()];
    std::thread::sleep(Duration::from_millis(50));
    for _ in 0..8 {
        pending.push(zenoh::Wait::wait(s.get("gsa/roof/info").timeout(Duration::from_secs(60))).unwrap());
    }
    let (mut full, mut answered) = (0, 0);
    for rx in pending {
        let r = rx.recv().expect("every request gets a reply");
        match r.result() {
            Ok(_) => answered += 1,
            Err(e) => {
                let m = gsa::bridge::protocol::read_text(e.payload(), "error").unwrap();
                assert!(m.contains("queue full (1 requests waiting)"), "{m}");
                full += 1;
            }
        }
    }
    assert!(full >= 6, "{full} refused as full, {answered} answered");
    assert!(answered >= 2, "the reset and the queued request: {answered}");
    assert_eq!(client(port, "roof").info().unwrap()["next_seq"], 1);
}

#[test]
fn a_second_bridge_refuses_to_serve_an_id_already_alive() {
    let (_first, port) = serve(&[("roof", &[("fill_level", 0.0)])]);
    let z = local_config(&[], &[&endpoint(port)]).unwrap();
    let e = Bridge::start(&config(&[("roof", &[("fill_level", 0.0)])]), z, quiet())
        .err()
        .expect("a second bridge served roof")
        .to_string();
    assert!(e.contains("already served"), "{e}");
    // Another id on the same network is fine.
    let z = local_config(&[], &[&endpoint(port)]).unwrap();
    Bridge::start(&config(&[("base", &[("fill_level", 0.0)])]), z, quiet()).unwrap();
}

#[test]
fn the_default_configuration_listens_on_loopback_only_and_scouts_nothing() {
    let z = local_config(&[], &[]).unwrap();
    let get = |k: &str| z.get_json(k).unwrap();
    assert_eq!(get("mode"), "\"peer\"");
    assert_eq!(get("scouting/multicast/enabled"), "false");
    assert_eq!(get("scouting/gossip/enabled"), "false");
    assert_eq!(get("listen/endpoints"), "[\"tcp/127.0.0.1:0\"]");
    assert_eq!(get("connect/endpoints"), "[]");
}

#[test]
fn the_acl_example_lets_alice_step_and_read_info_and_nothing_else() {
    let empty: &[(&str, f64)] = &[("fill_level", 0.0)];
    for (file, acl) in [("acl_bridge.json5", true), ("usrpwd_bridge.json5", false)] {
        let port = free_port();
        let b = Bridge::start(
            &config(&[("roof", empty)]),
            example_zenoh(file, Some(port), None),
            quiet(),
        )
        .unwrap();
        let alice = client_as(port, "roof", Some(("alice", "alice-secret"))).unwrap();
        assert!(alice.step(&step_req(1, 0.0, 0.1)).is_ok(), "{file}: alice could not step");
        assert!(alice.info().is_ok(), "{file}: alice could not read info");
        let denied = [
            ("reset", alice.reset().is_err()),
            ("state", alice.save().is_err()),
        ];
        for (what, is_denied) in denied {
            assert_eq!(is_denied, acl, "{file}: alice's {what}");
        }
        // Alice declares a queryable under the instance's keys; with the ACL, the bridge
        // never routes a query to it.
        let z = example_zenoh("usrpwd_client.json5", None, Some(port));
        let s = zenoh::Wait::wait(zenoh::open(z)).unwrap();
        let _q = zenoh::Wait::wait(
            s.declare_queryable("gsa/roof/extra")
                .callback(|q| {
                    let _ = zenoh::Wait::wait(q.reply("gsa/roof/extra", vec![1u8]));
                }),
        )
        .unwrap();
        std::thread::sleep(Duration::from_millis(300));
        let rx = zenoh::Wait::wait(
            b.session()
                .get("gsa/roof/extra")
                .timeout(Duration::from_secs(2)),
        )
        .unwrap();
        let reached = rx.recv().is_ok_and(|r| r.result().is_ok());
        assert_eq!(reached, !acl, "{file}: alice's queryable reached: {reached}");
    }
}

#[test]
fn make_certs_leaves_private_keys_readable_by_the_owner_only() {
    use std::os::unix::fs::PermissionsExt;
    let dir = certs("modes", "alice");
    for f in ["ca-key.pem", "bridge-key.pem", "client-key.pem"] {
        let mode = std::fs::metadata(dir.join(f)).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode, 0o600, "{f}: mode {mode:o}");
    }
}

#[test]
fn a_hostile_bridge_cannot_make_the_clients_allocate_what_its_replies_claim() {
    // A fake bridge: queryables under `evil/roof/` answering with crafted payloads.
    let port = free_port();
    let evil = zenoh::Wait::wait(zenoh::open(local_config(&[&endpoint(port)], &[]).unwrap())).unwrap();
    let seq1 = 1u64.to_le_bytes().to_vec();
    let huge = leb128(1 << 63);
    let replies: Vec<(&str, Vec<u8>)> = vec![
        ("state", [&seq1[..], &huge].concat()),
        ("step", [&seq1[..], &0f64.to_le_bytes(), &huge].concat()),
        ("reset", [&seq1[..], &[0]].concat()),
        ("info", [&leb128(1 << 40)[..], b"{}"].concat()),
    ];
    let mut qs = Vec::new();
    for (what, bytes) in replies {
        let k = format!("evil/roof/{what}");
        let reply_key = k.clone();
        qs.push(
            zenoh::Wait::wait(evil.declare_queryable(&k).callback(move |q| {
                let _ = zenoh::Wait::wait(q.reply(reply_key.clone(), bytes.clone()));
            }))
            .unwrap(),
        );
    }
    let z = local_config(&[], &[&endpoint(port)]).unwrap();
    let c = Client::connect(z, "evil", "roof", Duration::from_secs(5)).unwrap();
    std::thread::sleep(Duration::from_millis(300));
    let errors = [
        ("state", c.save().err().map(|e| e.to_string())),
        ("step", c.step(&step_req(1, 0.0, 0.0)).err().map(|e| e.to_string())),
        ("reset", c.reset().err().map(|e| e.to_string())),
        ("info", c.info().err().map(|e| e.to_string())),
    ];
    for (what, e) in errors {
        let e = e.unwrap_or_else(|| panic!("{what}: the crafted reply was accepted"));
        assert!(e.contains("malformed"), "{what}: {e}");
    }
}

#[test]
fn the_python_client_refuses_a_hostile_bridges_replies_too() {
    let port = free_port();
    let out = crate::fmi::python("hostile_bridge.py", &[&endpoint(port)]);
    for what in ["state", "step", "reset"] {
        assert!(
            out.lines().any(|l| l.starts_with(&format!("{what}: refused: malformed"))),
            "python {what}: {out}"
        );
    }
}
