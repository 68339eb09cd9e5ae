//! Where the status frames come from: a serial port (USB CDC or UART) or a TCP socket (the
//! emulated board's UART, `qemu … -serial tcp:…`). Reads wait at most [`READ_TIMEOUT`], so the
//! caller keeps its clock (health, stall detection) while the link is quiet.

use std::io::{self, Read};
use std::net::{TcpStream, ToSocketAddrs};
use std::time::Duration;

/// Longest a read waits for bytes.
pub const READ_TIMEOUT: Duration = Duration::from_millis(10);
/// Longest a TCP connection attempt waits.
const CONNECT_TIMEOUT: Duration = Duration::from_millis(500);

/// A source as given on the command line.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum SourceSpec {
    /// `--tcp HOST:PORT`.
    Tcp(String),
    /// A serial device path and its baud rate.
    Serial {
        /// Device, e.g. `/dev/ttyACM0`.
        path: String,
        /// Baud rate (ignored by USB CDC).
        baud: u32,
    },
}

impl std::fmt::Display for SourceSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SourceSpec::Tcp(a) => write!(f, "tcp {a}"),
            SourceSpec::Serial { path, baud } => write!(f, "serial {path} @ {baud}"),
        }
    }
}

/// An open link.
pub enum Link {
    /// A TCP connection.
    Tcp(TcpStream),
    /// A serial port.
    Serial(Box<dyn serialport::SerialPort>),
}

/// What a read gave.
#[derive(Debug)]
pub enum ReadOutcome {
    /// `n` bytes.
    Bytes(usize),
    /// Nothing within the read timeout.
    Idle,
    /// The link ended (closed by the other side, port gone), with the reason.
    Ended(String),
}

impl SourceSpec {
    /// Opens the source once.
    pub fn open(&self) -> io::Result<Link> {
        match self {
            SourceSpec::Tcp(addr) => {
                let mut last = io::Error::new(io::ErrorKind::NotFound, "no address");
                for a in addr.to_socket_addrs()? {
                    match TcpStream::connect_timeout(&a, CONNECT_TIMEOUT) {
                        Ok(s) => {
                            s.set_read_timeout(Some(READ_TIMEOUT))?;
                            s.set_nodelay(true)?;
                            return Ok(Link::Tcp(s));
                        }
                        Err(e) => last = e,
                    }
                }
                Err(last)
            }
            SourceSpec::Serial { path, baud } => serialport::new(path, *baud)
                .timeout(READ_TIMEOUT)
                .open()
                .map(Link::Serial)
                .map_err(io::Error::from),
        }
    }
}

impl Link {
    /// Reads what is there into `buf`, waiting at most [`READ_TIMEOUT`].
    pub fn read(&mut self, buf: &mut [u8]) -> ReadOutcome {
        let r = match self {
            Link::Tcp(s) => s.read(buf),
            Link::Serial(p) => p.read(buf),
        };
        match r {
            Ok(0) => ReadOutcome::Ended("closed by the other side".into()),
            Ok(n) => ReadOutcome::Bytes(n),
            Err(e)
                if matches!(
                    e.kind(),
                    io::ErrorKind::WouldBlock
                        | io::ErrorKind::TimedOut
                        | io::ErrorKind::Interrupted
                ) =>
            {
                ReadOutcome::Idle
            }
            Err(e) => ReadOutcome::Ended(e.to_string()),
        }
    }
}
