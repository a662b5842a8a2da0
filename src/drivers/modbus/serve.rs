//! Serving a [`RegisterBank`] with tokio-modbus on loopback TCP or on a pseudo-terminal (RTU),
//! each in a thread of its own, so that synchronous code (tests, benchmarks, the simulated
//! controller) can run a real Modbus peer beside the link it talks to.

use std::{
    io,
    net::SocketAddr,
    pin::Pin,
    task::{Context as TaskContext, Poll},
    thread::JoinHandle,
};

use serialport::{SerialPort, TTYPort};
use tokio::io::{AsyncRead, AsyncReadExt, AsyncWrite, AsyncWriteExt, ReadBuf};
use tokio::sync::oneshot;
use tokio_serial::SerialStream;

use super::bank::{BankService, Fault, RegisterBank};
use super::transport::crc16;

/// A running peer; dropping it stops the server.
#[derive(Debug)]
pub struct PeerHandle {
    stop: Option<oneshot::Sender<()>>,
    thread: Option<JoinHandle<()>>,
    /// The TCP address (TCP peers).
    pub address: Option<SocketAddr>,
    /// The serial device a client opens (RTU peers).
    pub port: Option<String>,
    _keep: Option<TTYPort>,
}

impl Drop for PeerHandle {
    fn drop(&mut self) {
        if let Some(stop) = self.stop.take() {
            let _ = stop.send(());
        }
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

fn runtime() -> io::Result<tokio::runtime::Runtime> {
    tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
}

/// A TCP stream that reads end-of-file once the bank has dropped a connection after it was
/// opened: the server then closes it, as a controller that drops a client.
struct Severable {
    stream: tokio::net::TcpStream,
    bank: RegisterBank,
    drops_seen: u64,
}

impl AsyncRead for Severable {
    fn poll_read(
        mut self: Pin<&mut Self>,
        cx: &mut TaskContext<'_>,
        buf: &mut ReadBuf<'_>,
    ) -> Poll<io::Result<()>> {
        if self.bank.drops() > self.drops_seen {
            return Poll::Ready(Ok(()));
        }
        Pin::new(&mut self.stream).poll_read(cx, buf)
    }
}

impl AsyncWrite for Severable {
    fn poll_write(
        mut self: Pin<&mut Self>,
        cx: &mut TaskContext<'_>,
        buf: &[u8],
    ) -> Poll<io::Result<usize>> {
        Pin::new(&mut self.stream).poll_write(cx, buf)
    }

    fn poll_flush(mut self: Pin<&mut Self>, cx: &mut TaskContext<'_>) -> Poll<io::Result<()>> {
        Pin::new(&mut self.stream).poll_flush(cx)
    }

    fn poll_shutdown(mut self: Pin<&mut Self>, cx: &mut TaskContext<'_>) -> Poll<io::Result<()>> {
        Pin::new(&mut self.stream).poll_shutdown(cx)
    }
}

/// Serves `bank` as unit `unit` over Modbus TCP on `address` (use `127.0.0.1:0` for a free
/// port; the handle says which).
pub fn serve_tcp(bank: RegisterBank, unit: u8, address: SocketAddr) -> io::Result<PeerHandle> {
    let std_listener = std::net::TcpListener::bind(address)?;
    std_listener.set_nonblocking(true)?;
    let address = std_listener.local_addr()?;
    let (stop, stopped) = oneshot::channel::<()>();
    let rt = runtime()?;
    let thread = std::thread::Builder::new()
        .name(format!("modbus-tcp-peer {address}"))
        .spawn(move || {
            rt.block_on(async move {
                let Ok(listener) = tokio::net::TcpListener::from_std(std_listener) else {
                    return;
                };
                let server = tokio_modbus::server::tcp::Server::new(listener);
                let on_connected = |stream, _addr| {
                    let bank = bank.clone();
                    async move {
                        let drops_seen = bank.drops();
                        let service = BankService {
                            bank: bank.clone(),
                            unit,
                        };
                        let stream = Severable {
                            stream,
                            bank,
                            drops_seen,
                        };
                        io::Result::Ok(Some((service, stream)))
                    }
                };
                let stopped = async move {
                    let _ = stopped.await;
                };
                let _ = server.serve_until(&on_connected, |_| {}, stopped).await;
            });
        })?;
    Ok(PeerHandle {
        stop: Some(stop),
        thread: Some(thread),
        address: Some(address),
        port: None,
        _keep: None,
    })
}

fn pty_name(port: &TTYPort) -> io::Result<String> {
    port.name()
        .ok_or_else(|| io::Error::other("the pseudo-terminal has no name"))
}

/// Serves `bank` as unit `unit` over Modbus RTU on a new pseudo-terminal; the handle's `port`
/// is the device the client opens. Between the client's pty and the tokio-modbus server's pty
/// a line carries the bytes, and makes the line faults ([`Fault::Garble`], [`Fault::BadCrc`]).
pub fn serve_rtu(bank: RegisterBank, unit: u8) -> io::Result<PeerHandle> {
    let (client_master, client_slave) = TTYPort::pair().map_err(io::Error::other)?;
    let (server_master, server_slave) = TTYPort::pair().map_err(io::Error::other)?;
    let port = pty_name(&client_slave)?;
    let (stop, stopped) = oneshot::channel::<()>();
    let rt = runtime()?;
    let thread = std::thread::Builder::new()
        .name(format!("modbus-rtu-peer {port}"))
        .spawn(move || {
            rt.block_on(async move {
                let (Ok(line_client), Ok(line_server), Ok(server_stream)) = (
                    SerialStream::try_from(client_master),
                    SerialStream::try_from(server_slave),
                    SerialStream::try_from(server_master),
                ) else {
                    return;
                };
                let server = tokio_modbus::server::rtu::Server::new(server_stream);
                let service = BankService {
                    bank: bank.clone(),
                    unit,
                };
                tokio::select! {
                    _ = server.serve_forever(service) => {}
                    _ = carry(line_client, line_server, bank) => {}
                    _ = stopped => {}
                }
            });
        })?;
    Ok(PeerHandle {
        stop: Some(stop),
        thread: Some(thread),
        address: None,
        port: Some(port),
        _keep: Some(client_slave),
    })
}

/// Carries bytes between the client's line and the server's, making the line faults.
async fn carry(
    mut client: SerialStream,
    mut server: SerialStream,
    bank: RegisterBank,
) -> io::Result<()> {
    let mut from_client = [0u8; 512];
    let mut from_server = [0u8; 512];
    loop {
        tokio::select! {
            n = client.read(&mut from_client) => {
                let n = n?;
                server.write_all(&from_client[..n]).await?;
            }
            n = server.read(&mut from_server) => {
                let n = n?;
                let reply = corrupt(&from_server[..n], bank.take_line_fault());
                client.write_all(&reply).await?;
            }
        }
    }
}

/// The bytes of `reply` as the line delivers them with `fault`.
fn corrupt(reply: &[u8], fault: Option<Fault>) -> Vec<u8> {
    let mut bytes = reply.to_vec();
    match fault {
        Some(Fault::BadCrc) if bytes.len() >= 4 => {
            let n = bytes.len();
            let crc = crc16(&bytes[..n - 2]) ^ 0x5A5A;
            bytes[n - 2..].copy_from_slice(&crc.to_le_bytes());
        }
        // Line noise: a few bytes that are no frame at all.
        Some(Fault::Garble) => bytes = vec![0xFF, 0x00, 0xFF],
        _ => {}
    }
    bytes
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_crc_keeps_the_body() {
        let frame = [1u8, 3, 2, 0, 7];
        let mut good = frame.to_vec();
        good.extend(crc16(&frame).to_le_bytes());
        let bad = corrupt(&good, Some(Fault::BadCrc));
        assert_eq!(bad[..5], frame);
        assert_ne!(bad[5..], good[5..]);
        assert_eq!(corrupt(&good, None), good);
    }
}
