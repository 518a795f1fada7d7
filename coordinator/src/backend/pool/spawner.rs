//! A thread that lives as long as the pool and starts every evaluator
//! process. Linux sends the parent-death signal (`PR_SET_PDEATHSIG`) when the
//! *thread* that forked a child exits, not the process: spawning from this
//! one thread ties the evaluators to the pool's lifetime, whichever thread
//! happens to use the pool.

use std::process::{Child, Command};
use std::sync::mpsc;
use std::thread::JoinHandle;

type Order = (Command, mpsc::Sender<std::io::Result<Child>>);

/// The spawning thread; dropping it ends the thread.
pub(super) struct Spawner {
    orders: Option<mpsc::Sender<Order>>,
    thread: Option<JoinHandle<()>>,
}

impl Spawner {
    pub(super) fn new() -> std::io::Result<Spawner> {
        let (orders, inbox) = mpsc::channel::<Order>();
        let thread = std::thread::Builder::new()
            .name("hoap-pool-spawner".into())
            .spawn(move || {
                for (mut command, reply) in inbox {
                    let _ = reply.send(command.spawn());
                }
            })?;
        Ok(Spawner {
            orders: Some(orders),
            thread: Some(thread),
        })
    }

    /// Starts `command` on the spawning thread.
    pub(super) fn spawn(&self, command: Command) -> std::io::Result<Child> {
        let (reply, answer) = mpsc::channel();
        let gone = || std::io::Error::other("the pool's spawner thread is gone");
        self.orders
            .as_ref()
            .ok_or_else(gone)?
            .send((command, reply))
            .map_err(|_| gone())?;
        answer.recv().map_err(|_| gone())?
    }
}

impl Drop for Spawner {
    fn drop(&mut self) {
        self.orders.take();
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}
