//! The pool's transport: its local iceoryx2 evaluators and, when the run
//! listens, remote zenoh evaluators, under one scheduler. Calls are routed
//! by worker id: the scheduler starts local workers (ids below
//! [`FIRST_JOINED_ID`]), remote ones join with ids from it up. The scheduler
//! sleeps on the iceoryx2 transport's `ready` event, which the zenoh
//! transport's threads also notify when something arrives from the network.

use std::time::Duration;

use hoap_protocol::Request;

use super::PoolError;
use super::iceoryx2::Iceoryx2Transport;
use super::transport::{Event, Exit, FIRST_JOINED_ID, Transport, WorkerId};
use super::zenoh::ZenohTransport;

/// Local evaluators, and remote ones if the run listens.
pub(crate) struct MixedTransport {
    pub(crate) local: Iceoryx2Transport,
    pub(crate) remote: Option<ZenohTransport>,
}

impl MixedTransport {
    fn by_id(&mut self, worker: WorkerId) -> Result<&mut dyn Transport, PoolError> {
        if worker < FIRST_JOINED_ID {
            return Ok(&mut self.local);
        }
        match &mut self.remote {
            Some(r) => Ok(r),
            None => Err(PoolError::Net(format!(
                "no remote evaluator {worker}: the run does not listen"
            ))),
        }
    }
}

impl Transport for MixedTransport {
    fn start(&mut self, worker: WorkerId) -> Result<(), PoolError> {
        self.by_id(worker)?.start(worker)
    }

    fn send(&mut self, worker: WorkerId, request: &Request) -> Result<(), PoolError> {
        self.by_id(worker)?.send(worker, request)
    }

    fn wake(&mut self, worker: WorkerId) -> Result<(), PoolError> {
        self.by_id(worker)?.wake(worker)
    }

    fn receive(&mut self, events: &mut Vec<Event>) -> Result<(), PoolError> {
        self.local.receive(events)?;
        if let Some(r) = &mut self.remote {
            r.receive(events)?;
        }
        Ok(())
    }

    fn wait(&mut self, timeout: Duration) -> Result<(), PoolError> {
        match &self.remote {
            None => self.local.wait(timeout),
            Some(r) if r.has_events() => Ok(()),
            // An arrival after the look notifies the ready event: no wake-up is lost.
            Some(_) => self.local.wait(timeout),
        }
    }

    fn stop_requested(&self) -> bool {
        self.local.stop_requested()
    }

    fn exited(&mut self, worker: WorkerId) -> Option<Exit> {
        self.by_id(worker).ok()?.exited(worker)
    }

    fn kill(&mut self, worker: WorkerId) {
        if let Ok(t) = self.by_id(worker) {
            t.kill(worker);
        }
    }

    fn shutdown(&mut self) {
        if let Some(r) = &mut self.remote {
            r.shutdown();
        }
        self.local.shutdown();
    }

    fn describe(&self, worker: WorkerId) -> String {
        match &self.remote {
            Some(r) if worker >= FIRST_JOINED_ID => r.describe(worker),
            _ => self.local.describe(worker),
        }
    }

    fn host(&self, worker: WorkerId) -> String {
        match &self.remote {
            Some(r) if worker >= FIRST_JOINED_ID => r.host(worker),
            _ => self.local.host(worker),
        }
    }
}
