//! One evaluator of the iceoryx2 transport: its process (own process group,
//! `PR_SET_PDEATHSIG`, started from the pool's [`Spawner`] thread) and the
//! coordinator's ends of its channels ([`CoordinatorChannel`]). What it is
//! doing is the scheduler's business, not the slot's.

use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use hoap_protocol::services::{self, CoordinatorChannel, Ipc, RunLimits};
use hoap_protocol::{Reply, Request};
use iceoryx2::prelude::*;

use super::PoolError;
use super::spawner::Spawner;

/// One evaluator process and its channels.
pub(crate) struct Slot {
    evaluator_id: u32,
    child: Child,
    channel: CoordinatorChannel,
}

/// What a slot needs to know to start its process.
pub(crate) struct SpawnSpec<'a> {
    pub spawner: &'a Spawner,
    pub bin: &'a Path,
    pub run_id: &'a str,
    pub task_file: &'a Path,
    pub iceoryx2_root: &'a Path,
    pub extra_args: &'a [String],
    pub parent_death_signal: bool,
    pub limits: RunLimits,
}

fn ipc_err<E: std::fmt::Debug>(what: &'static str) -> impl FnOnce(E) -> PoolError {
    move |e| PoolError::Ipc(format!("{what}: {e:?}"))
}

impl Slot {
    /// Creates the evaluator's services, then starts its process.
    pub(crate) fn start(
        node: &Node<Ipc>,
        evaluator_id: u32,
        spec: &SpawnSpec,
    ) -> Result<Slot, PoolError> {
        let channel = services::create_evaluator(node, spec.run_id, evaluator_id, spec.limits)
            .map_err(|e| PoolError::Ipc(e.to_string()))?;
        let child = spawn(evaluator_id, spec)?;
        Ok(Slot {
            evaluator_id,
            child,
            channel,
        })
    }

    pub(crate) fn evaluator_id(&self) -> u32 {
        self.evaluator_id
    }

    pub(crate) fn pid(&self) -> u32 {
        self.child.id()
    }

    /// Sends one request (does not wake the evaluator).
    pub(crate) fn send(&mut self, request: &Request) -> Result<(), PoolError> {
        let sample = self
            .channel
            .requests
            .loan_uninit()
            .map_err(ipc_err("loan"))?;
        sample
            .write_payload(*request)
            .send()
            .map_err(ipc_err("send"))?;
        Ok(())
    }

    /// Wakes the evaluator after requests were sent.
    pub(crate) fn wake(&self) -> Result<(), PoolError> {
        self.channel.wake.notify().map_err(ipc_err("wake"))?;
        Ok(())
    }

    /// The next reply that arrived, if any.
    pub(crate) fn receive(&self) -> Result<Option<Reply>, PoolError> {
        match self.channel.replies.receive() {
            Ok(sample) => Ok(sample.map(|s| *s)),
            Err(e) => Err(PoolError::Ipc(format!("receive: {e:?}"))),
        }
    }

    /// Whether the process has exited (reaps it if so).
    pub(crate) fn exited(&mut self) -> Option<std::process::ExitStatus> {
        self.child.try_wait().ok().flatten()
    }

    /// Kills the process at once and reaps it.
    pub(crate) fn kill(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }

    /// Asks the process to exit (SIGTERM); see [`Slot::reap_by`].
    pub(crate) fn terminate(&mut self) {
        if self.exited().is_none() {
            // SAFETY: signalling our own child by pid; it is not reaped yet, so the pid is still ours.
            unsafe {
                libc::kill(self.child.id() as i32, libc::SIGTERM);
            }
        }
    }

    /// Waits for the process to exit until `deadline`, then kills it.
    pub(crate) fn reap_by(&mut self, deadline: Instant) {
        while Instant::now() < deadline {
            if self.exited().is_some() {
                return;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        tracing::warn!(
            "pool: evaluator {} ignored SIGTERM, killing it",
            self.evaluator_id
        );
        self.kill();
    }
}

fn spawn(evaluator_id: u32, spec: &SpawnSpec) -> Result<Child, PoolError> {
    let mut command = Command::new(spec.bin);
    command
        .arg("--run-id")
        .arg(spec.run_id)
        .arg("--evaluator-id")
        .arg(evaluator_id.to_string())
        .arg("--task")
        .arg(spec.task_file)
        .arg("--iceoryx2-root")
        .arg(spec.iceoryx2_root)
        .args(spec.extra_args)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::inherit());
    use std::os::unix::process::CommandExt;
    let parent = std::process::id() as libc::pid_t;
    let death_signal = spec.parent_death_signal;
    // SAFETY: the closure runs between fork and exec and only calls
    // async-signal-safe functions (setpgid, prctl, getppid).
    unsafe {
        command.pre_exec(move || {
            // Its own process group: a terminal's Ctrl-C reaches the coordinator
            // only, which then stops its evaluators in order.
            if libc::setpgid(0, 0) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            if death_signal {
                // Die with the coordinator (strictly: with the spawning thread, see `spawner`).
                if libc::prctl(
                    libc::PR_SET_PDEATHSIG,
                    libc::SIGKILL as libc::c_ulong,
                    0,
                    0,
                    0,
                ) != 0
                {
                    return Err(std::io::Error::last_os_error());
                }
                if libc::getppid() != parent {
                    return Err(std::io::Error::other("the coordinator died during spawn"));
                }
            }
            Ok(())
        });
    }
    spec.spawner.spawn(command).map_err(|e| PoolError::Spawn {
        bin: spec.bin.display().to_string(),
        message: e.to_string(),
    })
}
