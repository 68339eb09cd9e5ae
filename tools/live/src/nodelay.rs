//! `TCP_NODELAY` for the WebSocket clients' connections, which the `foxglove` SDK (0.30.3, the
//! newest release) accepts without it and gives no way to set: Nagle's algorithm then holds a
//! small message back until the previous one is acknowledged, which added milliseconds to the
//! tail of the frame-to-client latency at 8 kHz (`docs/measurements.md`).
//!
//! The option is set on the SDK's *listening* socket instead, found in this process by its port:
//! on Linux (and the BSDs) a connection accepted on a listening socket inherits its
//! `TCP_NODELAY`, so every client's connection has it from its first byte, with no change to the
//! SDK. The listener is found through `/proc/self/net/tcp{,6}` (the listening sockets' inodes on
//! that port) and `/proc/self/fd` (which of this process's descriptors is one of them); the
//! tests check the inheritance on the machine they run on. Elsewhere this does nothing and says
//! so (the latency is then the SDK's own).

use std::collections::HashSet;
use std::io;

/// Sets `TCP_NODELAY` on every listening TCP socket of this process bound to `port` (IPv4 or
/// IPv6); returns how many there were. An error when none was found or one refused the option.
#[cfg(target_os = "linux")]
pub fn set_on_listener(port: u16) -> io::Result<usize> {
    let mut inodes = HashSet::new();
    for table in ["/proc/self/net/tcp", "/proc/self/net/tcp6"] {
        // No IPv6 in the kernel: no tcp6 table, nothing listens there.
        if let Ok(text) = std::fs::read_to_string(table) {
            inodes.extend(listening_inodes(&text, port));
        }
    }
    let mut set = 0;
    for entry in std::fs::read_dir("/proc/self/fd")? {
        let entry = entry?;
        let Ok(target) = std::fs::read_link(entry.path()) else {
            continue; // closed since the listing
        };
        let inode = target
            .to_str()
            .and_then(|t| t.strip_prefix("socket:["))
            .and_then(|t| t.strip_suffix(']'))
            .and_then(|t| t.parse::<u64>().ok());
        let Some(fd) = inode
            .filter(|i| inodes.contains(i))
            .and_then(|_| entry.file_name().to_str()?.parse::<i32>().ok())
        else {
            continue;
        };
        set_nodelay(fd)?;
        set += 1;
    }
    if set == 0 {
        return Err(io::Error::new(
            io::ErrorKind::NotFound,
            format!("no listening socket of this process on port {port}"),
        ));
    }
    Ok(set)
}

/// Not Linux: nothing is changed (the SDK's connections keep Nagle's algorithm).
#[cfg(not(target_os = "linux"))]
pub fn set_on_listener(_port: u16) -> io::Result<usize> {
    Err(io::Error::new(
        io::ErrorKind::Unsupported,
        "TCP_NODELAY on the SDK's listener is only set on Linux",
    ))
}

/// `TCP_NODELAY` on the socket `fd` of this process, read back.
#[cfg(target_os = "linux")]
#[allow(unsafe_code)]
fn set_nodelay(fd: i32) -> io::Result<()> {
    use std::mem::ManuallyDrop;
    use std::os::fd::FromRawFd;
    // SAFETY: `fd` is open in this process (just listed in /proc/self/fd as a TCP socket). The
    // `TcpStream` only borrows it for two `setsockopt`/`getsockopt` calls: `ManuallyDrop` never
    // closes it, and no I/O is done through it. Were the descriptor closed and reused in between
    // (the SDK stopping), the calls fail (`ENOTSOCK`) or set the option on another TCP socket of
    // this process, which is harmless.
    let s = ManuallyDrop::new(unsafe { std::net::TcpStream::from_raw_fd(fd) });
    s.set_nodelay(true)?;
    if s.nodelay()? {
        Ok(())
    } else {
        Err(io::Error::other("TCP_NODELAY did not stick"))
    }
}

/// The inodes of the sockets in LISTEN state (`0A`) on local port `port` in a
/// `/proc/net/tcp`-format table (`sl local_address rem_address st … uid timeout inode …`, the
/// local address as `HEXADDR:HEXPORT`).
fn listening_inodes(table: &str, port: u16) -> impl Iterator<Item = u64> + '_ {
    table.lines().skip(1).filter_map(move |line| {
        let f: Vec<&str> = line.split_whitespace().collect();
        let local_port = f.get(1)?.rsplit_once(':')?.1;
        (u16::from_str_radix(local_port, 16).ok()? == port && *f.get(3)? == "0A")
            .then(|| f.get(9)?.parse().ok())
            .flatten()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_gives_the_listeners_on_the_port() {
        let table = "  sl  local_address rem_address   st tx_queue rx_queue tr tm->when retrnsmt   uid  timeout inode
   0: 0100007F:223D 00000000:0000 0A 00000000:00000000 00:00000000 00000000     0        0 4242 1 0000000000000000 100 0 0 10 0
   1: 0100007F:223D 0100007F:9C40 01 00000000:00000000 00:00000000 00000000     0        0 4343 1 0000000000000000 20 4 30 10 -1
   2: 00000000:1F90 00000000:0000 0A 00000000:00000000 00:00000000 00000000     0        0 4444 1 0000000000000000 100 0 0 10 0";
        assert_eq!(listening_inodes(table, 8765).collect::<Vec<_>>(), [4242]);
        assert_eq!(listening_inodes(table, 8080).collect::<Vec<_>>(), [4444]);
        assert_eq!(listening_inodes(table, 1).count(), 0);
    }

    /// The premise on this machine: a connection accepted on a listener with `TCP_NODELAY` has
    /// it (and one accepted on a listener without it does not, so the check means something).
    #[cfg(target_os = "linux")]
    #[test]
    fn a_connection_accepted_on_the_listener_has_nodelay() {
        use std::net::{TcpListener, TcpStream};
        let plain = TcpListener::bind("127.0.0.1:0").unwrap();
        let _c = TcpStream::connect(plain.local_addr().unwrap()).unwrap();
        assert!(!plain.accept().unwrap().0.nodelay().unwrap());

        let listener = TcpListener::bind("127.0.0.1:0").unwrap();
        let port = listener.local_addr().unwrap().port();
        assert_eq!(set_on_listener(port).unwrap(), 1);
        let _c = TcpStream::connect(("127.0.0.1", port)).unwrap();
        let (accepted, _) = listener.accept().unwrap();
        assert!(accepted.nodelay().unwrap());
        // Another port: nothing of this process listens there.
        let free = TcpListener::bind("127.0.0.1:0").unwrap();
        let free_port = free.local_addr().unwrap().port();
        drop(free);
        assert!(set_on_listener(free_port).is_err());
    }
}
