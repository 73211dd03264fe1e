//! The protocol's datagram transport over UDP. The socket is non-blocking and a receive
//! polls it until the deadline with short sleeps: `SO_RCVTIMEO` rounds to the kernel tick
//! (several milliseconds late on a 5 ms budget), a 50 µs sleep rarely more than 0.3 ms.

use std::io;
use std::net::{SocketAddr, ToSocketAddrs as _, UdpSocket};
use std::time::Duration;

use crate::clock::Clock;
use crate::link::Transport;

/// A UDP socket connected to one drive.
#[derive(Debug)]
pub struct UdpTransport<C> {
    socket: UdpSocket,
    clock: C,
    poll: Duration,
}

/// Resolve `host:port` to one address.
pub fn resolve(addr: &str) -> io::Result<SocketAddr> {
    addr.to_socket_addrs()?.next().ok_or_else(|| {
        io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("{addr}: no such address"),
        )
    })
}

impl<C: Clock> UdpTransport<C> {
    /// Bind an ephemeral local port and connect it to `drive`.
    pub fn connect(drive: SocketAddr, clock: C) -> io::Result<Self> {
        let local: SocketAddr = if drive.is_ipv4() {
            SocketAddr::from(([0, 0, 0, 0], 0))
        } else {
            SocketAddr::from(([0u16; 8], 0))
        };
        let socket = UdpSocket::bind(local)?;
        socket.connect(drive)?;
        socket.set_nonblocking(true)?;
        Ok(UdpTransport {
            socket,
            clock,
            poll: Duration::from_micros(50),
        })
    }

    /// The local address.
    pub fn local_addr(&self) -> io::Result<SocketAddr> {
        self.socket.local_addr()
    }
}

impl<C: Clock> Transport for UdpTransport<C> {
    fn send(&mut self, frame: &[u8]) -> io::Result<()> {
        match self.socket.send(frame) {
            Ok(_) => Ok(()),
            // An ICMP port-unreachable from an earlier datagram: the drive is gone, which is
            // a missing reply (the error counter's business), not a send failure.
            Err(e) if e.kind() == io::ErrorKind::ConnectionRefused => Ok(()),
            Err(e) => Err(e),
        }
    }

    fn recv(&mut self, buf: &mut [u8], deadline: Duration) -> io::Result<Option<usize>> {
        loop {
            match self.socket.recv(buf) {
                Ok(n) => return Ok(Some(n)),
                Err(e)
                    if matches!(
                        e.kind(),
                        io::ErrorKind::WouldBlock
                            | io::ErrorKind::ConnectionRefused
                            | io::ErrorKind::Interrupted
                    ) => {}
                Err(e) => return Err(e),
            }
            let now = self.clock.now();
            if now >= deadline {
                return Ok(None);
            }
            std::thread::sleep((deadline - now).min(self.poll));
        }
    }
}
