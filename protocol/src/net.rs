//! What crosses the network between a coordinator and its remote evaluators
//! (the zenoh transport), defined once for both sides: the key expressions
//! of a run, the run's token, and the byte encoding of every message. This
//! module knows nothing of zenoh itself: keys are strings, messages bytes.
//!
//! # Keys
//!
//! Every key of a run is under its own prefix `hoap/<run key>` (the run key:
//! [`RUN_KEY_LEN`] random hex digits), so two runs on one network never meet:
//!
//! - `<prefix>/task` (queryable, coordinator): the task spec, the same framed
//!   bytes as the iceoryx2 task file ([`crate::wire::task_bytes`]); the query
//!   must carry the run's secret.
//! - `<prefix>/join` (queryable, coordinator): a [`JoinRequest`] in, a
//!   [`JoinReply`] out: a fresh evaluator id and a ticket, or a refusal.
//! - `<prefix>/job/<id>` (coordinator to evaluator `id`): [`ToWorker`].
//! - `<prefix>/reply/<id>` (evaluator `id` to coordinator): [`FromWorker`],
//!   first its hello, then its replies, each with its ticket.
//! - `<prefix>/alive/<id>`: evaluator `id`'s liveliness token.
//! - `<prefix>/coordinator`: the coordinator's liveliness token.
//! - `<prefix>/end`: the coordinator's last word: the run is over.
//!
//! # Token and ticket
//!
//! The run's token is `<run key>.<secret>` ([`Token`]): the run key names the
//! prefix, the secret ([`SECRET_LEN`] random hex digits) must be presented to
//! fetch the task and to join. A joined evaluator gets a random ticket, which
//! every message it sends carries; a message with a wrong ticket is dropped,
//! so a stranger on the network who learns the prefix cannot submit results.
//!
//! # Framing
//!
//! Every message is [`NET_MAGIC`], the [`WIRE_VERSION`] as u32 little-endian,
//! a tag byte and the message's fields, little-endian; a message of another
//! wire version does not decode ([`NetError::Version`]).

use crate::{
    Hello, MAX_GENES, MAX_METRICS, MAX_OBJECTIVES, MAX_ROBOTS, MAX_VALUES_PER_ROBOT, Reply,
    Request, WIRE_VERSION,
};

/// Hex digits of a run key.
pub const RUN_KEY_LEN: usize = 16;
/// Hex digits of a run's secret.
pub const SECRET_LEN: usize = 32;
/// The first bytes of every network message.
pub const NET_MAGIC: &[u8; 4] = b"HOAP";
/// Longest host name a [`JoinRequest`] carries [bytes].
pub const MAX_HOST_LEN: usize = 255;
/// Longest refusal reason a [`JoinReply`] carries [bytes].
pub const MAX_REASON_LEN: usize = 1024;

/// The key prefix of run `run_key`.
pub fn run_prefix(run_key: &str) -> String {
    format!("hoap/{run_key}")
}

/// The task queryable's key.
pub fn task_key(prefix: &str) -> String {
    format!("{prefix}/task")
}

/// The join queryable's key.
pub fn join_key(prefix: &str) -> String {
    format!("{prefix}/join")
}

/// Where evaluator `id` receives its jobs.
pub fn job_key(prefix: &str, id: u32) -> String {
    format!("{prefix}/job/{id}")
}

/// Where evaluator `id` sends its hello and replies.
pub fn reply_key(prefix: &str, id: u32) -> String {
    format!("{prefix}/reply/{id}")
}

/// Every evaluator's reply key.
pub fn replies_wildcard(prefix: &str) -> String {
    format!("{prefix}/reply/*")
}

/// Evaluator `id`'s liveliness token.
pub fn alive_key(prefix: &str, id: u32) -> String {
    format!("{prefix}/alive/{id}")
}

/// Every evaluator's liveliness token.
pub fn alive_wildcard(prefix: &str) -> String {
    format!("{prefix}/alive/*")
}

/// The coordinator's liveliness token.
pub fn coordinator_key(prefix: &str) -> String {
    format!("{prefix}/coordinator")
}

/// The end-of-run key.
pub fn end_key(prefix: &str) -> String {
    format!("{prefix}/end")
}

/// The evaluator id at the end of a `<prefix>/<kind>/<id>` key.
pub fn id_of_key(key: &str) -> Option<u32> {
    let last = key.rsplit('/').next()?;
    if last.is_empty() || !last.bytes().all(|b| b.is_ascii_digit()) || last.len() > 10 {
        return None;
    }
    last.parse().ok()
}

/// A run's token: its run key and its secret, written `<run key>.<secret>`.
#[derive(Clone, PartialEq, Eq)]
pub struct Token {
    run_key: String,
    secret: String,
}

impl std::fmt::Debug for Token {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // Never log the secret.
        write!(f, "Token({}.…)", self.run_key)
    }
}

/// Why a token does not parse.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "bad run token: expected <run key>.<secret>, {RUN_KEY_LEN} and {SECRET_LEN} lowercase hex digits (as `hoap-evo run --listen` prints it)"
)]
pub struct BadToken;

fn is_hex(s: &str, len: usize) -> bool {
    s.len() == len && s.bytes().all(|b| matches!(b, b'0'..=b'9' | b'a'..=b'f'))
}

impl Token {
    /// A token of `run_key` and `secret` (hex digits of [`RUN_KEY_LEN`] and
    /// [`SECRET_LEN`]), from a source of randomness the caller chooses.
    pub fn from_random(run_key: u64, secret: u128) -> Token {
        Token {
            run_key: format!("{run_key:016x}"),
            secret: format!("{secret:032x}"),
        }
    }

    /// Parses `<run key>.<secret>`; surrounding white space is ignored (a token file's newline).
    pub fn parse(text: &str) -> Result<Token, BadToken> {
        let (run_key, secret) = text.trim().split_once('.').ok_or(BadToken)?;
        if !is_hex(run_key, RUN_KEY_LEN) || !is_hex(secret, SECRET_LEN) {
            return Err(BadToken);
        }
        Ok(Token {
            run_key: run_key.into(),
            secret: secret.into(),
        })
    }

    pub fn run_key(&self) -> &str {
        &self.run_key
    }

    pub fn secret(&self) -> &str {
        &self.secret
    }

    /// The key prefix of the token's run.
    pub fn prefix(&self) -> String {
        run_prefix(&self.run_key)
    }

    /// The token as text: `<run key>.<secret>`.
    pub fn reveal(&self) -> String {
        format!("{}.{}", self.run_key, self.secret)
    }

    /// Whether `secret` is this token's secret, in time independent of where they differ.
    pub fn secret_matches(&self, secret: &str) -> bool {
        let (a, b) = (self.secret.as_bytes(), secret.as_bytes());
        a.len() == b.len() && a.iter().zip(b).fold(0u8, |acc, (x, y)| acc | (x ^ y)) == 0
    }
}

/// An evaluator's request to join a run.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct JoinRequest {
    /// The run's secret (from the token).
    pub secret: String,
    /// The evaluator's [`WIRE_VERSION`].
    pub wire_version: u32,
    /// Hash of the task the evaluator holds.
    pub task_hash: u64,
    pub pid: u32,
    /// The evaluator's host name, for humans.
    pub host: String,
}

/// The coordinator's answer to a [`JoinRequest`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum JoinReply {
    /// Joined as evaluator `evaluator_id`; every message carries `ticket`.
    Accepted { evaluator_id: u32, ticket: u64 },
    /// Not joined, and why.
    Refused(String),
}

/// A message from the coordinator to one evaluator.
// Decoded once per job and gone: boxing the request would buy nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ToWorker {
    /// A job.
    Job(Request),
    /// The coordinator took the evaluator out of service (hung, garbage):
    /// it forgets what it holds and may join again.
    Retire,
}

/// A message from one evaluator to the coordinator, with its ticket.
#[derive(Debug, Clone, PartialEq)]
pub enum FromWorker {
    /// Ready for work (sent once, after its job subscriber exists).
    Hello { ticket: u64, hello: Hello },
    /// The answer to a job.
    Reply { ticket: u64, reply: Box<Reply> },
}

/// Why a network message does not decode.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum NetError {
    #[error("not a hoap-evo message (bad magic)")]
    Magic,
    #[error("wire version {found}, this side speaks {WIRE_VERSION}")]
    Version { found: u32 },
    #[error("unknown message tag {0}")]
    Tag(u8),
    #[error("truncated or overlong message")]
    Length,
    #[error("a field out of range: {0}")]
    Field(&'static str),
}

const TAG_JOB: u8 = 1;
const TAG_RETIRE: u8 = 2;
const TAG_HELLO: u8 = 3;
const TAG_REPLY: u8 = 4;
const TAG_JOIN: u8 = 5;
const TAG_ACCEPTED: u8 = 6;
const TAG_REFUSED: u8 = 7;
const TAG_TASK_QUERY: u8 = 8;
const TAG_END: u8 = 9;

struct Writer(Vec<u8>);

impl Writer {
    fn new(tag: u8) -> Writer {
        let mut bytes = NET_MAGIC.to_vec();
        bytes.extend_from_slice(&WIRE_VERSION.to_le_bytes());
        bytes.push(tag);
        Writer(bytes)
    }
    fn u32(&mut self, v: u32) -> &mut Self {
        self.0.extend_from_slice(&v.to_le_bytes());
        self
    }
    fn u64(&mut self, v: u64) -> &mut Self {
        self.0.extend_from_slice(&v.to_le_bytes());
        self
    }
    fn f64(&mut self, v: f64) -> &mut Self {
        self.0.extend_from_slice(&v.to_le_bytes());
        self
    }
    fn text(&mut self, s: &str) -> &mut Self {
        self.u32(s.len() as u32);
        self.0.extend_from_slice(s.as_bytes());
        self
    }
    fn done(&mut self) -> Vec<u8> {
        std::mem::take(&mut self.0)
    }
}

struct Reader<'a>(&'a [u8]);

impl<'a> Reader<'a> {
    /// Checks the header and returns the tag and a reader of the fields.
    fn open(bytes: &'a [u8]) -> Result<(u8, Reader<'a>), NetError> {
        if bytes.len() < 9 {
            return Err(if bytes.starts_with(NET_MAGIC) || bytes.len() < 4 {
                NetError::Length
            } else {
                NetError::Magic
            });
        }
        if &bytes[..4] != NET_MAGIC {
            return Err(NetError::Magic);
        }
        let found = u32::from_le_bytes(bytes[4..8].try_into().expect("4 bytes"));
        if found != WIRE_VERSION {
            return Err(NetError::Version { found });
        }
        Ok((bytes[8], Reader(&bytes[9..])))
    }
    fn take(&mut self, n: usize) -> Result<&'a [u8], NetError> {
        if self.0.len() < n {
            return Err(NetError::Length);
        }
        let (head, rest) = self.0.split_at(n);
        self.0 = rest;
        Ok(head)
    }
    fn u32(&mut self) -> Result<u32, NetError> {
        Ok(u32::from_le_bytes(self.take(4)?.try_into().expect("4")))
    }
    fn u64(&mut self) -> Result<u64, NetError> {
        Ok(u64::from_le_bytes(self.take(8)?.try_into().expect("8")))
    }
    fn f64(&mut self) -> Result<f64, NetError> {
        Ok(f64::from_le_bytes(self.take(8)?.try_into().expect("8")))
    }
    fn text(&mut self, max: usize, what: &'static str) -> Result<String, NetError> {
        let len = self.u32()? as usize;
        if len > max {
            return Err(NetError::Field(what));
        }
        String::from_utf8(self.take(len)?.to_vec()).map_err(|_| NetError::Field(what))
    }
    fn end(&self) -> Result<(), NetError> {
        if self.0.is_empty() {
            Ok(())
        } else {
            Err(NetError::Length)
        }
    }
}

fn write_hello(w: &mut Writer, h: &Hello) {
    w.u32(h.wire_version)
        .u32(h.evaluator_id)
        .u32(h.pid)
        .u64(h.task_hash);
}

fn read_hello(r: &mut Reader) -> Result<Hello, NetError> {
    Ok(Hello {
        wire_version: r.u32()?,
        evaluator_id: r.u32()?,
        pid: r.u32()?,
        _reserved: 0,
        task_hash: r.u64()?,
    })
}

fn write_reply(w: &mut Writer, r: &Reply) {
    w.u64(r.job_id)
        .u64(r.task_hash)
        .u32(r.evaluator_id)
        .u32(r.status)
        .u32(r.reason)
        .u32(r.objective_count)
        .u32(r.metric_count)
        .u32(r.robot_count)
        .u32(r.values_per_robot)
        .u32(r.lethal_flags)
        .u32(r.lethal_joint)
        .u32(r.lethal_robots[0])
        .u32(r.lethal_robots[1])
        .f64(r.fell_at_s)
        .f64(r.lethal_at_s)
        .f64(r.lethal_value)
        .f64(r.lethal_limit);
    // Only the counted prefixes travel (a reply the evaluator built has valid
    // counts; clamp anyway).
    let objectives = (r.objective_count as usize).min(MAX_OBJECTIVES);
    let metrics = (r.metric_count as usize).min(MAX_METRICS);
    let values = (r.robot_count as usize * r.values_per_robot as usize)
        .min(MAX_ROBOTS * MAX_VALUES_PER_ROBOT);
    for v in r.objectives[..objectives]
        .iter()
        .chain(&r.metrics[..metrics])
        .chain(&r.robot_values[..values])
    {
        w.f64(*v);
    }
    w.u64(r.sim_steps).f64(r.eval_time_s).f64(r.eval_cpu_s);
}

fn read_reply(r: &mut Reader) -> Result<Reply, NetError> {
    let mut reply = Reply {
        job_id: r.u64()?,
        task_hash: r.u64()?,
        evaluator_id: r.u32()?,
        status: r.u32()?,
        reason: r.u32()?,
        objective_count: r.u32()?,
        metric_count: r.u32()?,
        robot_count: r.u32()?,
        values_per_robot: r.u32()?,
        lethal_flags: r.u32()?,
        lethal_joint: r.u32()?,
        lethal_robots: [r.u32()?, r.u32()?],
        fell_at_s: r.f64()?,
        lethal_at_s: r.f64()?,
        lethal_value: r.f64()?,
        lethal_limit: r.f64()?,
        objectives: [0.0; MAX_OBJECTIVES],
        metrics: [0.0; MAX_METRICS],
        robot_values: [0.0; MAX_ROBOTS * MAX_VALUES_PER_ROBOT],
        sim_steps: 0,
        eval_time_s: 0.0,
        eval_cpu_s: 0.0,
    };
    let bounded = |n: u32, max: usize, what| {
        if n as usize <= max {
            Ok(n as usize)
        } else {
            Err(NetError::Field(what))
        }
    };
    let objectives = bounded(reply.objective_count, MAX_OBJECTIVES, "objective count")?;
    let metrics = bounded(reply.metric_count, MAX_METRICS, "metric count")?;
    let robots = bounded(reply.robot_count, MAX_ROBOTS, "robot count")?;
    let per = bounded(
        reply.values_per_robot,
        MAX_VALUES_PER_ROBOT,
        "values per robot",
    )?;
    for v in reply.objectives[..objectives]
        .iter_mut()
        .chain(reply.metrics[..metrics].iter_mut())
        .chain(reply.robot_values[..robots * per].iter_mut())
    {
        *v = r.f64()?;
    }
    reply.sim_steps = r.u64()?;
    reply.eval_time_s = r.f64()?;
    reply.eval_cpu_s = r.f64()?;
    Ok(reply)
}

impl ToWorker {
    pub fn encode(&self) -> Vec<u8> {
        match self {
            ToWorker::Job(req) => {
                let mut w = Writer::new(TAG_JOB);
                w.u64(req.job_id).u64(req.task_hash).u32(req.gene_count);
                // A request the coordinator built has a valid count; clamp anyway.
                let count = (req.gene_count as usize).min(MAX_GENES);
                for g in &req.genes[..count] {
                    w.f64(*g);
                }
                w.done()
            }
            ToWorker::Retire => Writer::new(TAG_RETIRE).done(),
        }
    }

    /// Decodes a message; `Ok(None)` is the end-of-run message ([`encode_end`]).
    pub fn decode(bytes: &[u8]) -> Result<Option<ToWorker>, NetError> {
        let (tag, mut r) = Reader::open(bytes)?;
        let message = match tag {
            TAG_JOB => {
                let job_id = r.u64()?;
                let task_hash = r.u64()?;
                let count = r.u32()? as usize;
                if count > MAX_GENES {
                    return Err(NetError::Field("gene count"));
                }
                let mut genes = Vec::with_capacity(count);
                for _ in 0..count {
                    genes.push(r.f64()?);
                }
                let req = Request::new(job_id, task_hash, &genes).expect("count checked");
                Some(ToWorker::Job(req))
            }
            TAG_RETIRE => Some(ToWorker::Retire),
            TAG_END => None,
            t => return Err(NetError::Tag(t)),
        };
        r.end()?;
        Ok(message)
    }
}

/// The end-of-run message, published on [`end_key`].
pub fn encode_end() -> Vec<u8> {
    Writer::new(TAG_END).done()
}

impl FromWorker {
    pub fn encode(&self) -> Vec<u8> {
        match self {
            FromWorker::Hello { ticket, hello } => {
                let mut w = Writer::new(TAG_HELLO);
                w.u64(*ticket);
                write_hello(&mut w, hello);
                w.done()
            }
            FromWorker::Reply { ticket, reply } => {
                let mut w = Writer::new(TAG_REPLY);
                w.u64(*ticket);
                write_reply(&mut w, reply);
                w.done()
            }
        }
    }

    pub fn decode(bytes: &[u8]) -> Result<FromWorker, NetError> {
        let (tag, mut r) = Reader::open(bytes)?;
        let message = match tag {
            TAG_HELLO => FromWorker::Hello {
                ticket: r.u64()?,
                hello: read_hello(&mut r)?,
            },
            TAG_REPLY => FromWorker::Reply {
                ticket: r.u64()?,
                reply: Box::new(read_reply(&mut r)?),
            },
            t => return Err(NetError::Tag(t)),
        };
        r.end()?;
        Ok(message)
    }
}

impl JoinRequest {
    pub fn encode(&self) -> Vec<u8> {
        let mut w = Writer::new(TAG_JOIN);
        w.text(&self.secret)
            .u32(self.wire_version)
            .u64(self.task_hash)
            .u32(self.pid);
        let mut host = self.host.as_str();
        while host.len() > MAX_HOST_LEN {
            let mut cut = MAX_HOST_LEN;
            while !host.is_char_boundary(cut) {
                cut -= 1;
            }
            host = &host[..cut];
        }
        w.text(host).done()
    }

    /// Decodes a join request of this wire version.
    pub fn decode(bytes: &[u8]) -> Result<JoinRequest, NetError> {
        let (tag, mut r) = Reader::open(bytes)?;
        if tag != TAG_JOIN {
            return Err(NetError::Tag(tag));
        }
        Self::fields(&mut r)
    }

    /// Decodes a join request of any wire version whose layout is this one's
    /// (the header's version is ignored; the field says what the evaluator speaks).
    pub fn decode_any_version(bytes: &[u8]) -> Result<JoinRequest, NetError> {
        if bytes.len() < 9 || &bytes[..4] != NET_MAGIC {
            return Err(NetError::Magic);
        }
        if bytes[8] != TAG_JOIN {
            return Err(NetError::Tag(bytes[8]));
        }
        Self::fields(&mut Reader(&bytes[9..]))
    }

    fn fields(r: &mut Reader) -> Result<JoinRequest, NetError> {
        let join = JoinRequest {
            secret: r.text(SECRET_LEN, "secret")?,
            wire_version: r.u32()?,
            task_hash: r.u64()?,
            pid: r.u32()?,
            host: r.text(MAX_HOST_LEN, "host")?,
        };
        r.end()?;
        Ok(join)
    }
}

impl JoinReply {
    pub fn encode(&self) -> Vec<u8> {
        match self {
            JoinReply::Accepted {
                evaluator_id,
                ticket,
            } => Writer::new(TAG_ACCEPTED)
                .u32(*evaluator_id)
                .u64(*ticket)
                .done(),
            JoinReply::Refused(why) => {
                let mut cut = why.len().min(MAX_REASON_LEN);
                while !why.is_char_boundary(cut) {
                    cut -= 1;
                }
                Writer::new(TAG_REFUSED).text(&why[..cut]).done()
            }
        }
    }

    pub fn decode(bytes: &[u8]) -> Result<JoinReply, NetError> {
        let (tag, mut r) = Reader::open(bytes)?;
        let reply = match tag {
            TAG_ACCEPTED => JoinReply::Accepted {
                evaluator_id: r.u32()?,
                ticket: r.u64()?,
            },
            TAG_REFUSED => JoinReply::Refused(r.text(MAX_REASON_LEN, "reason")?),
            t => return Err(NetError::Tag(t)),
        };
        r.end()?;
        Ok(reply)
    }
}

/// The payload of a task query: the run's secret.
pub fn encode_task_query(secret: &str) -> Vec<u8> {
    Writer::new(TAG_TASK_QUERY).text(secret).done()
}

/// The secret a task query carries.
pub fn decode_task_query(bytes: &[u8]) -> Result<String, NetError> {
    let (tag, mut r) = Reader::open(bytes)?;
    if tag != TAG_TASK_QUERY {
        return Err(NetError::Tag(tag));
    }
    let secret = r.text(SECRET_LEN, "secret")?;
    r.end()?;
    Ok(secret)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tokens_parse_and_refuse_garbage() {
        let t = Token::from_random(0xabc, 7);
        let text = t.reveal();
        assert_eq!(text.len(), RUN_KEY_LEN + 1 + SECRET_LEN);
        let back = Token::parse(&format!("{text}\n")).unwrap();
        assert_eq!(back, t);
        assert_eq!(back.prefix(), "hoap/0000000000000abc");
        assert!(back.secret_matches(t.secret()));
        assert!(!back.secret_matches(&"0".repeat(SECRET_LEN - 1)));
        assert!(!back.secret_matches(&format!("{:032x}", 8)));
        for bad in [
            "",
            "x",
            "abc.def",
            &text.to_uppercase(),
            &text.replace('.', ""),
        ] {
            assert_eq!(Token::parse(bad), Err(BadToken), "{bad}");
        }
        assert!(!format!("{t:?}").contains(t.secret()));
    }

    #[test]
    fn messages_round_trip() {
        let req = Request::new(9, 0xfeed, &[0.25, 0.5, 1.0]).unwrap();
        let m = ToWorker::Job(req);
        assert_eq!(ToWorker::decode(&m.encode()).unwrap(), Some(m));
        assert_eq!(
            ToWorker::decode(&ToWorker::Retire.encode()).unwrap(),
            Some(ToWorker::Retire)
        );
        assert_eq!(ToWorker::decode(&encode_end()).unwrap(), None);
        let hello = Hello {
            wire_version: WIRE_VERSION,
            evaluator_id: 3,
            pid: 44,
            _reserved: 0,
            task_hash: 55,
        };
        let m = FromWorker::Hello { ticket: 6, hello };
        assert_eq!(FromWorker::decode(&m.encode()).unwrap(), m);
        let mut reply = crate::wire::refusal(1, 2, 3, crate::RefusalCode::WrongTask);
        reply.metric_count = 5;
        reply.metrics[4] = 1.5;
        reply.objective_count = 2;
        reply.objectives[1] = -2.0;
        reply.robot_count = 3;
        reply.values_per_robot = 2;
        reply.robot_values[5] = 0.75;
        reply.lethal_flags = 15;
        reply.lethal_robots = [1, 2];
        reply.lethal_value = 20.6;
        reply.eval_cpu_s = 0.125;
        let m = FromWorker::Reply {
            ticket: 8,
            reply: Box::new(reply),
        };
        assert_eq!(FromWorker::decode(&m.encode()).unwrap(), m);
        let join = JoinRequest {
            secret: "s".repeat(SECRET_LEN),
            wire_version: WIRE_VERSION,
            task_hash: 1,
            pid: 2,
            host: "h".into(),
        };
        assert_eq!(JoinRequest::decode(&join.encode()).unwrap(), join);
        for r in [
            JoinReply::Accepted {
                evaluator_id: 1 << 31,
                ticket: 5,
            },
            JoinReply::Refused("wrong token".into()),
        ] {
            assert_eq!(JoinReply::decode(&r.encode()).unwrap(), r);
        }
        assert_eq!(decode_task_query(&encode_task_query("abc")).unwrap(), "abc");
    }

    #[test]
    fn bad_messages_are_errors_not_panics() {
        let good = ToWorker::Job(Request::new(1, 2, &[0.5; 4]).unwrap()).encode();
        assert_eq!(ToWorker::decode(b"nonsense!"), Err(NetError::Magic));
        assert_eq!(ToWorker::decode(b"HO"), Err(NetError::Length));
        let mut other = good.clone();
        other[4] ^= 0xff;
        assert!(matches!(
            ToWorker::decode(&other),
            Err(NetError::Version { .. })
        ));
        for n in 0..good.len() {
            assert!(ToWorker::decode(&good[..n]).is_err(), "prefix {n}");
        }
        let mut long = good.clone();
        long.push(0);
        assert_eq!(ToWorker::decode(&long), Err(NetError::Length));
        let mut many = good.clone();
        many[25..29].copy_from_slice(&(MAX_GENES as u32 + 1).to_le_bytes());
        assert_eq!(ToWorker::decode(&many), Err(NetError::Field("gene count")));
        assert!(FromWorker::decode(&good).is_err());
        assert!(JoinReply::decode(&good).is_err());
        let mut join = JoinRequest {
            secret: "s".into(),
            wire_version: 999,
            task_hash: 1,
            pid: 2,
            host: "h".repeat(1000),
        }
        .encode();
        assert_eq!(
            JoinRequest::decode_any_version(&join).unwrap().host.len(),
            MAX_HOST_LEN
        );
        join[4] ^= 0xff;
        assert!(JoinRequest::decode(&join).is_err());
        assert_eq!(
            JoinRequest::decode_any_version(&join).unwrap().wire_version,
            999
        );
        assert_eq!(id_of_key("hoap/x/reply/17"), Some(17));
        for bad in [
            "hoap/x/reply/",
            "hoap/x/reply/a",
            "hoap/x/reply/99999999999",
        ] {
            assert_eq!(id_of_key(bad), None, "{bad}");
        }
    }
}
