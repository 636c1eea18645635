//! `autopilot view`: the operator's map view, a ground station of its own. It talks MAVLink to
//! the daemon over UDP, rebuilds the map from MAP_INFO / MAP_TILE, and serves one page with a
//! WebSocket (`/ws`) on 127.0.0.1:8080 unless told otherwise. The state and all validation
//! live in `autopilot::view`; this file only moves bytes.

use anyhow::{bail, Context as _};
use autopilot::gcs::frame::{self, Outbound};
use autopilot::view::request::{self, InputStats};
use autopilot::view::{link, model::ViewModel, ws, PAGE_HTML};
use std::net::SocketAddr;
use std::process::ExitCode;
use std::sync::Arc;
use std::time::Duration;
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::{TcpListener, TcpStream, UdpSocket};
use tokio::sync::{mpsc, watch};

/// View options.
#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    /// Daemon link: udpin:ADDR:PORT (listen; the daemon's udpout target) or udpout:HOST:PORT.
    #[arg(long, default_value = "udpin:127.0.0.1:14550")]
    pub gcs: String,
    /// HTTP / WebSocket address of the page (loopback unless you mean otherwise).
    #[arg(long, default_value = "127.0.0.1:8080")]
    pub listen: SocketAddr,
    /// Bundled map name whose berths to mark (harbour, basin, open); none by default.
    #[arg(long)]
    pub map: Option<String>,
    /// Radius of the inflation overlay [m].
    #[arg(long, default_value_t = 0.3)]
    pub inflation_m: f64,
}

/// Runs the view until Ctrl-C.
///
/// # Errors
/// Bad flags or a socket that cannot be bound; the dispatcher prints it in one line and exits 2.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    start(args).map(|()| ExitCode::SUCCESS)
}

enum Input {
    Mav(Vec<u8>, SocketAddr),
    Text(Vec<u8>),
    BadFrame,
}

fn start(args: Args) -> anyhow::Result<()> {
    let (udpin, addr) = match args.gcs.split_once(':') {
        Some(("udpin", a)) => (true, a),
        Some(("udpout", a)) => (false, a),
        _ => bail!(
            "--gcs {:?}: expected udpin:ADDR:PORT or udpout:HOST:PORT",
            args.gcs
        ),
    };
    let addr: SocketAddr = std::net::ToSocketAddrs::to_socket_addrs(addr)
        .ok()
        .and_then(|mut a| a.next())
        .with_context(|| format!("--gcs {:?}: {addr:?} is not HOST:PORT", args.gcs))?;
    if !(args.inflation_m.is_finite() && (0.0..=5.0).contains(&args.inflation_m)) {
        bail!("--inflation-m {}: expected 0..5 m", args.inflation_m);
    }
    let mut model = ViewModel::default();
    if let Some(name) = &args.map {
        let b = autopilot::world::bundled(name).with_context(|| format!("--map {name:?}"))?;
        model.set_berths(
            b.info
                .berths
                .iter()
                .map(|b| {
                    let h = mav_dialect::units::rad_to_deg(b.pose.psi_rad).rem_euclid(360.0);
                    ([b.pose.x_m, b.pose.y_m, h], b.name.clone())
                })
                .collect(),
        );
    }
    if !args.listen.ip().is_loopback() {
        eprintln!(
            "autopilot view: serving on {} (not loopback): anyone who reaches it can dock the boat",
            args.listen
        );
    }
    let rt = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()?;
    rt.block_on(serve(args, udpin, addr, model))
}

async fn serve(
    args: Args,
    udpin: bool,
    addr: SocketAddr,
    mut model: ViewModel,
) -> anyhow::Result<()> {
    let socket = if udpin {
        UdpSocket::bind(addr)
            .await
            .with_context(|| format!("udpin:{addr}"))?
    } else {
        UdpSocket::bind(SocketAddr::from(([0, 0, 0, 0], 0))).await?
    };
    let socket = Arc::new(socket);
    let listener = TcpListener::bind(args.listen)
        .await
        .with_context(|| format!("--listen {}", args.listen))?;
    eprintln!("autopilot view: http://{}/", args.listen);
    let (tx, mut rx) = mpsc::channel::<Input>(256);
    let (map_tx, map_rx) = watch::channel(Arc::new(Vec::<u8>::new()));
    let (tel_tx, tel_rx) = watch::channel(Arc::new(Vec::<u8>::new()));
    {
        let s = socket.clone();
        let tx = tx.clone();
        tokio::spawn(async move {
            let mut buf = vec![0u8; 65_536];
            loop {
                match s.recv_from(&mut buf).await {
                    Ok((n, peer)) => {
                        if tx.send(Input::Mav(buf[..n].to_vec(), peer)).await.is_err() {
                            break;
                        }
                    }
                    Err(_) => tokio::time::sleep(Duration::from_millis(10)).await,
                }
            }
        });
    }
    tokio::spawn(accept(listener, args.listen, tx.clone(), map_rx, tel_rx));
    drop(tx);

    let mut peer = (!udpin).then_some(addr);
    let mut link = link::ViewLink::default();
    let mut stats = InputStats::default();
    let mut decode = frame::DecodeStats::default();
    let mut seq: u8 = 0;
    let mut send_errors: u64 = 0;
    let t0 = tokio::time::Instant::now();
    let mut tick = tokio::time::interval(Duration::from_millis(100));
    let mut last_tel = Vec::new();
    loop {
        let mut out = Vec::new();
        tokio::select! {
            input = rx.recv() => match input {
                Some(Input::Mav(bytes, from)) => {
                    peer = Some(from);
                    for f in frame::decode_datagram(&bytes, &mut decode) {
                        if let Some(m) = &f.message {
                            let sys = u8::try_from(f.header.system_id).unwrap_or(0);
                            link.heard(m, sys, f.header.component_id, t0.elapsed());
                            model.apply(m);
                        }
                    }
                }
                Some(Input::Text(bytes)) => {
                    let parsed = std::str::from_utf8(&bytes)
                        .map_err(|_| request::RequestError::NotObject)
                        .and_then(|t| request::parse(t, model.bounds().as_ref()));
                    match parsed.ok().and_then(|r| link.command(&r)) {
                        Some(cmd) => {
                            stats.accepted += 1;
                            out.push(cmd);
                        }
                        None => stats.rejected += 1,
                    }
                }
                Some(Input::BadFrame) => stats.bad_frames += 1,
                None => bail!("every input closed"),
            },
            _ = tick.tick() => {
                if model.take_map_dirty() {
                    if let Some(m) = model.map_frame(args.inflation_m) {
                        let _ = map_tx.send(Arc::new(ws::encode(2, &m)));
                    }
                }
                model.set_input_stats(&stats);
                let t = serde_json::to_vec(&model.telemetry())?;
                if t != last_tel {
                    let _ = tel_tx.send(Arc::new(ws::encode(1, &t)));
                    last_tel = t;
                }
            }
            _ = tokio::signal::ctrl_c() => break,
        }
        out.extend(link.poll(t0.elapsed(), model.mirror.tiles_applied > 0));
        if let Some(p) = peer {
            for m in out {
                let bytes = frame::encode(
                    &Outbound::Message(m),
                    link::SYSTEM_ID,
                    link::COMPONENT_ID,
                    seq,
                );
                seq = seq.wrapping_add(1);
                if socket.try_send_to(&bytes, p).is_err() {
                    send_errors += 1;
                }
            }
        }
    }
    eprintln!(
        "autopilot view: stopped; frames {} dropped {}; browser requests accepted {} rejected {} bad frames {}; send errors {send_errors}",
        decode.frames, decode.dropped, stats.accepted, stats.rejected, stats.bad_frames
    );
    Ok(())
}

async fn accept(
    l: TcpListener,
    me: SocketAddr,
    tx: mpsc::Sender<Input>,
    map_rx: watch::Receiver<Arc<Vec<u8>>>,
    tel_rx: watch::Receiver<Arc<Vec<u8>>>,
) {
    while let Ok((stream, _)) = l.accept().await {
        let (tx, m, t) = (tx.clone(), map_rx.clone(), tel_rx.clone());
        tokio::spawn(async move {
            let _ = client(stream, me, tx, m, t).await;
        });
    }
}

/// Host / Origin must name this server (a foreign web page must not drive the boat, and DNS
/// rebinding must not reach it).
fn same_origin(value: &str, me: SocketAddr) -> bool {
    let v = value.trim_start_matches("http://");
    let port = me.port();
    v == me.to_string() || v == format!("localhost:{port}") || v == format!("127.0.0.1:{port}")
}

async fn client(
    mut s: TcpStream,
    me: SocketAddr,
    tx: mpsc::Sender<Input>,
    mut map_rx: watch::Receiver<Arc<Vec<u8>>>,
    mut tel_rx: watch::Receiver<Arc<Vec<u8>>>,
) -> anyhow::Result<()> {
    let mut head = Vec::new();
    let mut buf = [0u8; 2048];
    let read = async {
        while !head.windows(4).any(|w| w == b"\r\n\r\n") {
            let n = s.read(&mut buf).await?;
            if n == 0 || head.len() > 8192 {
                bail!("bad request head");
            }
            head.extend_from_slice(&buf[..n]);
        }
        Ok(())
    };
    tokio::time::timeout(Duration::from_secs(5), read).await??;
    let text = String::from_utf8_lossy(&head).into_owned();
    let path = text.lines().next().unwrap_or("");
    let host_ok = ws::header(&text, "Host").is_some_and(|h| same_origin(h, me));
    let origin_ok = ws::header(&text, "Origin").is_none_or(|o| same_origin(o, me));
    if !host_ok || !origin_ok {
        s.write_all(b"HTTP/1.1 403 Forbidden\r\nContent-Length: 0\r\nConnection: close\r\n\r\n")
            .await?;
        return Ok(());
    }
    if path.starts_with("GET / ") || path.starts_with("GET /index.html ") {
        let r = format!(
            "HTTP/1.1 200 OK\r\nContent-Type: text/html; charset=utf-8\r\nContent-Length: {}\r\nCache-Control: no-store\r\nConnection: close\r\n\r\n",
            PAGE_HTML.len()
        );
        s.write_all(r.as_bytes()).await?;
        s.write_all(PAGE_HTML.as_bytes()).await?;
        return Ok(());
    }
    let key = ws::header(&text, "Sec-WebSocket-Key");
    let upgrade = ws::header(&text, "Upgrade").is_some_and(|u| u.eq_ignore_ascii_case("websocket"));
    let (true, Some(key)) = (path.starts_with("GET /ws ") && upgrade, key) else {
        s.write_all(b"HTTP/1.1 404 Not Found\r\nContent-Length: 0\r\nConnection: close\r\n\r\n")
            .await?;
        return Ok(());
    };
    let r = format!(
        "HTTP/1.1 101 Switching Protocols\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Accept: {}\r\n\r\n",
        ws::accept_key(key)
    );
    s.write_all(r.as_bytes()).await?;
    map_rx.mark_changed();
    tel_rx.mark_changed();
    let (mut rd, mut wr) = s.into_split();
    let (ctl_tx, mut ctl_rx) = mpsc::channel::<Vec<u8>>(8);
    let reader = async move {
        let mut pending = Vec::new();
        let mut buf = [0u8; 4096];
        loop {
            let n = rd.read(&mut buf).await?;
            if n == 0 {
                return anyhow::Ok(());
            }
            pending.extend_from_slice(&buf[..n]);
            loop {
                match ws::decode(&pending) {
                    Ok(None) => break,
                    Ok(Some((frame, used))) => {
                        pending.drain(..used);
                        match frame {
                            ws::Incoming::Text(t) => {
                                // Backpressure: a flood waits here, it is not queued without bound.
                                tx.send(Input::Text(t)).await?;
                            }
                            ws::Incoming::Binary(_) => tx.send(Input::BadFrame).await?,
                            ws::Incoming::Ping(p) => {
                                let _ = ctl_tx.send(ws::encode(10, &p)).await;
                            }
                            ws::Incoming::Pong => {}
                            ws::Incoming::Close => {
                                let _ = ctl_tx.send(ws::encode(8, &[])).await;
                                return Ok(());
                            }
                        }
                    }
                    Err(_) => {
                        tx.send(Input::BadFrame).await?;
                        let _ = ctl_tx.send(ws::encode(8, &1002u16.to_be_bytes())).await;
                        return Ok(());
                    }
                }
            }
        }
    };
    let writer = async move {
        loop {
            tokio::select! {
                r = map_rx.changed() => {
                    r?;
                    let m = map_rx.borrow_and_update().clone();
                    if !m.is_empty() { wr.write_all(&m).await?; }
                }
                r = tel_rx.changed() => {
                    r?;
                    let t = tel_rx.borrow_and_update().clone();
                    if !t.is_empty() { wr.write_all(&t).await?; }
                }
                c = ctl_rx.recv() => match c {
                    Some(c) => {
                        wr.write_all(&c).await?;
                        if c.first() == Some(&0x88) { return anyhow::Ok(()); }
                    }
                    None => return Ok(()),
                },
            }
        }
    };
    tokio::select! {
        r = reader => r,
        r = writer => r,
    }
}
