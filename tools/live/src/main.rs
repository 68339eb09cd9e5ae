//! `soleguard-live`: watch a foot live in Foxglove. See `tools/live/README.md`.

use std::io::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use clap::Parser;
use soleguard_live::live::{Options, run};
use soleguard_live::sdk_log::SdkLog;
use soleguard_live::source::SourceSpec;

/// Reads a board's status frames from a serial port or TCP, serves them to Foxglove over
/// WebSocket (channels /soleguard/status, /soleguard/transitions, /soleguard/link,
/// /soleguard/link_events, and /soleguard/scene with --sole) and records them with --out-mcap.
/// Reconnects after a reset or unplug; prints the link's final health as one JSON line on
/// stdout when it ends (Ctrl-C, SIGTERM, or a stop option).
#[derive(Parser, Debug)]
#[command(name = "soleguard-live", version)]
struct Args {
    /// Serial device (USB CDC or UART), e.g. /dev/ttyACM0.
    #[arg(conflicts_with = "tcp", required_unless_present = "tcp")]
    port: Option<String>,
    /// Baud rate of the serial port (USB CDC ignores it).
    #[arg(long, default_value_t = 921_600)]
    baud: u32,
    /// Read from a TCP socket instead, e.g. the emulated board's UART (scripts/live-demo.sh).
    #[arg(long, value_name = "HOST:PORT")]
    tcp: Option<String>,
    /// Foxglove WebSocket server address (port 0: any free port, printed on stderr).
    #[arg(long, value_name = "HOST:PORT", default_value = "127.0.0.1:8765")]
    ws: String,
    /// Do not serve WebSocket (only record, with --out-mcap).
    #[arg(long)]
    no_ws: bool,
    /// Record the same channels to this MCAP file.
    #[arg(long, value_name = "FILE")]
    out_mcap: Option<PathBuf>,
    /// The board's sample rate (Hz), for counting dropped frames; learnt from the frames if not
    /// given.
    #[arg(long, value_name = "HZ")]
    rate: Option<f64>,
    /// The sole, for the 3D view (outline and ZMP): circle:R, rect:LxW (half-length x
    /// half-width) or polygon:x1,y1;x2,y2;... (m).
    #[arg(long, value_name = "SOLE")]
    sole: Option<String>,
    /// No frame for this long while connected is reported as a stall (ms).
    #[arg(long, value_name = "MS", default_value_t = 500)]
    stall_ms: u64,
    /// Wait between attempts to (re)open the source (ms).
    #[arg(long, value_name = "MS", default_value_t = 500)]
    retry_ms: u64,
    /// Messages queued per Foxglove client before its oldest are dropped.
    #[arg(long, value_name = "N", default_value_t = 16_384)]
    ws_backlog: usize,
    /// Stop after this many good frames.
    #[arg(long, value_name = "N")]
    max_frames: Option<u64>,
    /// Stop after this many seconds.
    #[arg(long, value_name = "S")]
    duration: Option<f64>,
    /// Stop when the link ends instead of reconnecting.
    #[arg(long)]
    exit_on_eof: bool,
    /// Print the SDK's informational messages too.
    #[arg(long)]
    verbose: bool,
}

fn main() -> ExitCode {
    let args = Args::parse();
    let source = match (&args.tcp, &args.port) {
        (Some(a), _) => SourceSpec::Tcp(a.clone()),
        (None, Some(p)) => SourceSpec::Serial {
            path: p.clone(),
            baud: args.baud,
        },
        (None, None) => unreachable!("clap requires a port or --tcp"),
    };
    let mut opts = Options::new(source);
    opts.ws = (!args.no_ws).then(|| args.ws.clone());
    opts.out_mcap = args.out_mcap.clone();
    opts.rate_hz = args.rate;
    opts.stall = Duration::from_millis(args.stall_ms.max(1));
    opts.retry = Duration::from_millis(args.retry_ms.max(1));
    opts.ws_backlog = args.ws_backlog.max(1);
    opts.max_frames = args.max_frames;
    opts.exit_on_eof = args.exit_on_eof;
    if let Some(d) = args.duration {
        if !(d.is_finite() && d >= 0.0) {
            eprintln!("soleguard-live: --duration {d}: expected seconds >= 0");
            return ExitCode::from(2);
        }
        let Ok(d) = Duration::try_from_secs_f64(d) else {
            eprintln!("soleguard-live: --duration {d}: too long");
            return ExitCode::from(2);
        };
        opts.duration = Some(d);
    }
    if let Some(r) = args.rate
        && !(r.is_finite() && r > 0.0)
    {
        eprintln!("soleguard-live: --rate {r}: expected a rate in Hz > 0");
        return ExitCode::from(2);
    }
    if let Some(s) = &args.sole {
        match soleguard_logs::sole::parse_sole(s) {
            Ok(sole) => opts.sole = Some(sole),
            Err(e) => {
                eprintln!("soleguard-live: {e}");
                return ExitCode::from(2);
            }
        }
    }

    let (tx, rx) = std::sync::mpsc::channel();
    // Only fails if a subscriber is already set, which nothing here does.
    let _ = tracing::subscriber::set_global_default(SdkLog::new(tx.clone(), args.verbose));

    let stop = Arc::new(AtomicBool::new(false));
    let stop_on_signal = stop.clone();
    std::thread::spawn(move || {
        let Ok(rt) = tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()
        else {
            return;
        };
        rt.block_on(async {
            #[cfg(unix)]
            {
                use tokio::signal::unix::{SignalKind, signal};
                let Ok(mut term) = signal(SignalKind::terminate()) else {
                    let _ = tokio::signal::ctrl_c().await;
                    return;
                };
                tokio::select! {
                    _ = tokio::signal::ctrl_c() => {}
                    _ = term.recv() => {}
                }
            }
            #[cfg(not(unix))]
            let _ = tokio::signal::ctrl_c().await;
        });
        stop_on_signal.store(true, Ordering::Relaxed);
    });

    let result = run(&opts, &stop, (tx, rx), |port| {
        if let (Some(port), Some(a)) = (port, &opts.ws) {
            let host = a.rsplit_once(':').map_or("127.0.0.1", |(h, _)| h);
            eprintln!(
                "soleguard-live: Foxglove WebSocket on ws://{host}:{port} (Foxglove: Open \
                 connection, Foxglove WebSocket; layout: tools/live/foxglove-layout.json)"
            );
        }
        eprintln!("soleguard-live: reading {}", opts.source);
    });
    match result {
        Ok(summary) => {
            let line = serde_json::to_string(&summary).unwrap_or_default();
            let _ = writeln!(std::io::stdout(), "{line}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("soleguard-live: {e}");
            ExitCode::FAILURE
        }
    }
}
