//! The run configuration: TOML with every field defaulted and unknown fields
//! refused, overridden by command-line flags. Errors name the file, the line
//! and the field (or the flag). The defaults are a kick MOGA on the process
//! pool sized to finish in a few minutes on 2 cores.
//!
//! The tables that belong to the tasks (`hoap_tasks::TaskTables::NAMES`:
//! each task's options and the tables tasks share) are held whole as a
//! [`TaskTables`]: hoap-tasks deserialises and checks them, with their places
//! in the file, and this module names no task.
//!
//! File paths (the tasks' base motions, `[remote] auth_dictionary`) in a
//! configuration file are relative to that file's directory; they are made absolute (canonical) as
//! the configuration is loaded, so the run directory's `config.toml` names
//! the same files from any working directory.

use std::path::{Path, PathBuf};

use hoap_pipeline::toml_place::place;

use serde::{Deserialize, Serialize};
use toml::Spanned;
use toml::de::{DeTable, DeValue};

use hoap_tasks::{LimitsOptions, TaskError, TaskKind, TaskSpec, TaskTables};

use crate::cli::{AlgorithmName, BackendName, RunArgs};
use crate::search::GaConfig;
use crate::search::MigrationConfig;
use crate::search::MogaConfig;
use crate::search::{AlgorithmKind, InitConfig, SearchConfig, SearchError};
use crate::search::{CrossoverConfig, MutationConfig};

/// Default islands, individuals per island and generations. A kick
/// evaluation costs about 0.5-1 s of CPU, so 2 x 8 x (8 + 1) = 144
/// evaluations take about 1-2 minutes on 2 cores. To be tuned once the real
/// kick timings exist.
pub(crate) const DEFAULT_ISLANDS: usize = 2;
pub(crate) const DEFAULT_POPULATION: usize = 8;
pub(crate) const DEFAULT_GENERATIONS: usize = 8;
/// Default size of the front archive.
pub(crate) const DEFAULT_ARCHIVE_CAPACITY: usize = 200;

/// Upper bounds of the numbers a configuration (or a flag) may hold. They are
/// checked before anything is allocated or looped over, so that a typo such
/// as `population = 2147483648` is an error naming the field instead of an
/// allocation that aborts, and they fit the machines this project runs on
/// (a few cores, a few GB). To go beyond one, change the constant here.
pub mod limits {
    /// Islands of a run.
    pub const MAX_ISLANDS: usize = 256;
    /// Individuals per island.
    pub const MAX_POPULATION: usize = 100_000;
    /// Individuals of all islands together (islands x population).
    pub const MAX_INDIVIDUALS: usize = 1_000_000;
    /// Generations of a run.
    pub const MAX_GENERATIONS: usize = 1_000_000;
    /// Evaluator processes or threads.
    pub const MAX_EVALUATORS: usize = 256;
    /// Members of the front archive.
    pub const MAX_ARCHIVE_CAPACITY: usize = 100_000;
    /// Size of a configuration file [bytes].
    pub const MAX_CONFIG_BYTES: u64 = 1 << 20;
}
use limits::*;

/// Where evaluations run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BackendKind {
    /// The iceoryx2 pool of evaluator processes.
    Processes,
    /// In-process rayon threads.
    Threads,
}

/// A whole run configuration (plain values first, then tables, as TOML wants).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RunConfig {
    pub task: TaskKind,
    pub algorithm: AlgorithmKind,
    pub islands: usize,
    /// Individuals per island.
    pub population: usize,
    pub generations: usize,
    /// Evaluator processes or threads; absent means one per available core.
    pub evaluators: Option<usize>,
    pub backend: BackendKind,
    pub seed: u64,
    pub archive_capacity: usize,
    pub crossover: CrossoverConfig,
    pub mutation: MutationConfig,
    pub migration: MigrationConfig,
    pub ga: GaConfig,
    pub moga: MogaConfig,
    pub init: InitConfig,
    /// The tasks' tables, written in place as top-level tables; read by
    /// [`RunConfig::parse`] from the tables `TaskTables::NAMES` lists.
    #[serde(flatten, skip_deserializing)]
    pub tasks: TaskTables,
    /// Remote evaluators (`run --listen`); absent from config.toml when unset.
    #[serde(skip_serializing_if = "RemoteOptions::is_unset")]
    pub remote: RemoteOptions,
}

/// How a run that listens (`hoap-evo run --listen`) lets remote evaluators in.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RemoteOptions {
    /// zenoh's user/password dictionary (a file of `user:password` lines)
    /// remote evaluators must authenticate against; required to listen on
    /// anything but loopback.
    pub auth_dictionary: Option<PathBuf>,
}

impl RemoteOptions {
    fn is_unset(&self) -> bool {
        *self == RemoteOptions::default()
    }
}

impl Default for RunConfig {
    fn default() -> Self {
        RunConfig {
            task: TaskKind::default(),
            algorithm: AlgorithmKind::Moga,
            islands: DEFAULT_ISLANDS,
            population: DEFAULT_POPULATION,
            generations: DEFAULT_GENERATIONS,
            evaluators: None,
            backend: BackendKind::Processes,
            seed: 1,
            archive_capacity: DEFAULT_ARCHIVE_CAPACITY,
            crossover: CrossoverConfig::default(),
            mutation: MutationConfig::default(),
            migration: MigrationConfig::default(),
            ga: GaConfig::default(),
            moga: MogaConfig::default(),
            init: InitConfig::default(),
            tasks: TaskTables::default(),
            remote: RemoteOptions::default(),
        }
    }
}

/// A configuration error, located.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    #[error("{file}: cannot read")]
    Read {
        file: String,
        source: std::io::Error,
    },
    #[error("{file}:{line}:{column}: {message}")]
    Parse {
        file: String,
        line: usize,
        column: usize,
        message: String,
    },
    #[error("{place}: {field}: {message}")]
    Invalid {
        place: String,
        field: String,
        message: String,
    },
}

/// Where the values of a configuration came from, to locate errors.
#[derive(Clone, Debug, Default)]
pub struct ConfigSource {
    /// The file read, if any.
    pub file: Option<PathBuf>,
    /// Its text.
    pub text: String,
    /// Fields set by command-line flags (`population`, ...).
    pub flags: Vec<&'static str>,
}

impl ConfigSource {
    /// An error about `field` (dotted: `crossover.probability`), placed at
    /// its flag, its line in the file, or the file / the defaults.
    pub fn invalid(&self, field: &str, message: impl Into<String>) -> ConfigError {
        if self.flags.contains(&field) {
            let place = "command line".to_string();
            return ConfigError::Invalid {
                place,
                field: format!("--{field}"),
                message: message.into(),
            };
        }
        let place = if let Some(file) = &self.file {
            match find_place(&self.text, field) {
                Some((line, column)) => format!("{}:{line}:{column}", file.display()),
                None => file.display().to_string(),
            }
        } else {
            "default configuration".to_string()
        };
        ConfigError::Invalid {
            place,
            field: field.to_string(),
            message: message.into(),
        }
    }

    /// Locates a search-core validation error.
    pub fn search_error(&self, e: SearchError) -> ConfigError {
        match e {
            SearchError::Config { field, message } => self.invalid(field, message),
        }
    }
}

/// Reads a configuration file of at most [`MAX_CONFIG_BYTES`].
pub(crate) fn read_bounded(path: &Path) -> Result<String, ConfigError> {
    use std::io::Read;
    let read_error = |e| ConfigError::Read {
        file: path.display().to_string(),
        source: e,
    };
    let file = std::fs::File::open(path).map_err(read_error)?;
    let mut text = String::new();
    file.take(MAX_CONFIG_BYTES + 1)
        .read_to_string(&mut text)
        .map_err(read_error)?;
    if text.len() as u64 > MAX_CONFIG_BYTES {
        return Err(ConfigError::Invalid {
            place: path.display().to_string(),
            field: "(file)".into(),
            message: format!("is larger than {MAX_CONFIG_BYTES} bytes"),
        });
    }
    Ok(text)
}

/// The 1-based line and column of the value of `field` (dotted: `key` or
/// `table.key`) in TOML `text`, if the text sets it.
fn find_place(text: &str, field: &str) -> Option<(usize, usize)> {
    let root = DeTable::parse(text).ok()?;
    let mut table = root.get_ref();
    let mut keys = field.split('.').peekable();
    while let Some(key) = keys.next() {
        let value = table.get(key)?;
        if keys.peek().is_none() {
            let at = place(text, value.span().start);
            return Some((at.line, at.column));
        }
        let DeValue::Table(inner) = value.get_ref() else {
            return None;
        };
        table = inner;
    }
    None
}

impl RunConfig {
    /// Parses TOML `text` read from `file`: the tables `TaskTables::NAMES`
    /// lists go to hoap-tasks' [`TaskTables`], the rest to the run's own
    /// fields; either's error names the file, line, column and field.
    pub fn parse(text: &str, file: &Path) -> Result<Self, ConfigError> {
        let located = |e: toml::de::Error| {
            let place = place(text, e.span().map_or(0, |s| s.start));
            let message = e.message().trim();
            ConfigError::Parse {
                file: file.display().to_string(),
                line: place.line,
                column: place.column,
                message: match place.key {
                    Some(key) => format!("{key}: {message}"),
                    None => message.to_string(),
                },
            }
        };
        let root = DeTable::parse(text).map_err(located)?;
        let span = root.span();
        let (mut own, mut tasks) = (DeTable::new(), DeTable::new());
        for (key, value) in root.into_inner() {
            let to = if TaskTables::NAMES.contains(&key.get_ref().as_ref()) {
                &mut tasks
            } else {
                &mut own
            };
            to.insert(key, value);
        }
        let part = |table| toml::de::Deserializer::from(Spanned::new(span.clone(), table));
        let mut config = RunConfig::deserialize(part(own)).map_err(located)?;
        config.tasks = TaskTables::deserialize(part(tasks)).map_err(located)?;
        Ok(config)
    }

    /// Reads a config file (or the defaults without one), resolves its file
    /// paths (see [`RunConfig::resolve_paths`]) and applies the flags.
    pub fn load(args: &RunArgs) -> Result<(Self, ConfigSource), ConfigError> {
        let mut source = ConfigSource::default();
        let mut config = match &args.config {
            Some(path) => {
                let text = read_bounded(path)?;
                let c = RunConfig::parse(&text, path)?;
                source.file = Some(path.clone());
                source.text = text;
                c
            }
            None => RunConfig::default(),
        };
        config.resolve_paths(&source)?;
        source.flags = config.apply_flags(args);
        config.validate(&source)?;
        Ok((config, source))
    }

    /// Every file path of the configuration, by its dotted field name.
    fn paths_mut(&mut self) -> Vec<(&'static str, &mut Option<PathBuf>)> {
        let mut paths = self.tasks.paths_mut();
        paths.push(("remote.auth_dictionary", &mut self.remote.auth_dictionary));
        paths
    }

    /// Makes every file path absolute and canonical: a relative path
    /// resolves against the directory of `source`'s file (the working
    /// directory without one). A path that names no readable file is an
    /// error at its field's line.
    pub fn resolve_paths(&mut self, source: &ConfigSource) -> Result<(), ConfigError> {
        self.resolve_paths_with(source, false)
    }

    /// [`RunConfig::resolve_paths`] for a run directory's `config.toml`. A
    /// run made before paths were stored absolute holds them relative to the
    /// working directory it was started from, and its checkpoint's hashes
    /// cover them as written: such a path (relative, no file beside the run's
    /// config.toml, a file from the working directory) is kept as written, with
    /// a warning, so that the run can still be resumed from there.
    pub fn resolve_run_paths(&mut self, source: &ConfigSource) -> Result<(), ConfigError> {
        self.resolve_paths_with(source, true)
    }

    fn resolve_paths_with(
        &mut self,
        source: &ConfigSource,
        keep_legacy: bool,
    ) -> Result<(), ConfigError> {
        let base = match &source.file {
            Some(file) => file
                .parent()
                .filter(|p| !p.as_os_str().is_empty())
                .unwrap_or(Path::new("."))
                .to_path_buf(),
            None => PathBuf::from("."),
        };
        for (field, path) in self.paths_mut() {
            let Some(given) = path.as_ref() else {
                continue;
            };
            let joined = base.join(given);
            if keep_legacy && given.is_relative() && !joined.exists() && given.is_file() {
                tracing::warn!(
                    "{}: {field} = {:?} is read relative to the working directory, as written by \
                     an older hoap-evo (new runs store absolute paths)",
                    source.file.as_deref().unwrap_or(Path::new("?")).display(),
                    given.display().to_string()
                );
                continue;
            }
            let resolved = std::fs::canonicalize(&joined).map_err(|e| {
                let relative = if given.is_relative() && source.file.is_some() {
                    " (a relative path is relative to the configuration file's directory)"
                } else {
                    ""
                };
                source.invalid(field, format!("{}: {e}{relative}", joined.display()))
            })?;
            *path = Some(resolved);
        }
        Ok(())
    }

    /// Applies command-line overrides; returns the fields they set.
    pub fn apply_flags(&mut self, args: &RunArgs) -> Vec<&'static str> {
        let mut set = Vec::new();
        if let Some(t) = args.task {
            self.task = t;
            set.push("task");
        }
        if let Some(a) = args.algorithm {
            self.algorithm = match a {
                AlgorithmName::Ga => AlgorithmKind::Ga,
                AlgorithmName::Moga => AlgorithmKind::Moga,
                AlgorithmName::Nsga2 => AlgorithmKind::Nsga2,
            };
            set.push("algorithm");
        }
        if let Some(b) = args.backend {
            self.backend = match b {
                BackendName::Processes => BackendKind::Processes,
                BackendName::Threads => BackendKind::Threads,
            };
            set.push("backend");
        }
        macro_rules! flag {
            ($field:ident, $wrap:expr) => {
                if let Some(v) = args.$field {
                    self.$field = $wrap(v);
                    set.push(stringify!($field));
                }
            };
        }
        flag!(islands, |v| v);
        flag!(population, |v| v);
        flag!(generations, |v| v);
        flag!(evaluators, Some);
        flag!(seed, |v| v);
        set
    }

    /// Checks values that need no task; the search re-checks against the
    /// problem. Every count is bounded here (see [`limits`]) before anything
    /// is allocated for it, and products are checked for overflow.
    pub fn validate(&self, source: &ConfigSource) -> Result<(), ConfigError> {
        let range = |field: &str, value: usize, low: usize, high: usize| {
            if (low..=high).contains(&value) {
                Ok(())
            } else {
                Err(source.invalid(
                    field,
                    format!(
                        "{value} is outside [{low}, {high}] (upper bounds: `limits` in coordinator/src/run/config.rs)"
                    ),
                ))
            }
        };
        if let Some(e) = self.evaluators {
            if e == 0 {
                return Err(source.invalid(
                    "evaluators",
                    "must be at least 1 (leave it out for one per core)",
                ));
            }
            range("evaluators", e, 1, MAX_EVALUATORS)?;
        }
        range("islands", self.islands, 1, MAX_ISLANDS)?;
        range("population", self.population, 2, MAX_POPULATION)?;
        match self.islands.checked_mul(self.population) {
            Some(n) if n <= MAX_INDIVIDUALS => {}
            _ => {
                let field =
                    if source.flags.contains(&"population") || !source.flags.contains(&"islands") {
                        "population"
                    } else {
                        "islands"
                    };
                return Err(source.invalid(
                    field,
                    format!(
                        "islands x population = {} x {} is more than {MAX_INDIVIDUALS} individuals",
                        self.islands, self.population
                    ),
                ));
            }
        }
        range("generations", self.generations, 0, MAX_GENERATIONS)?;
        range(
            "archive_capacity",
            self.archive_capacity,
            2,
            MAX_ARCHIVE_CAPACITY,
        )?;
        range(
            "migration.migrants",
            self.migration.migrants,
            0,
            self.population - 1,
        )?;
        range("ga.elites", self.ga.elites, 0, self.population - 1)?;
        range("ga.tournament", self.ga.tournament, 1, self.population)?;
        if self.seed > i64::MAX as u64 {
            return Err(source.invalid("seed", format!("must be at most {}", i64::MAX)));
        }
        self.tasks
            .validate(self.task)
            .map_err(|e| source.invalid(&e.field, e.message))
    }

    /// The task this configuration runs, built from its tables; a sample of
    /// robots (`[robots] count` > 1) without a seed of its own is drawn with
    /// the run's.
    pub fn build_task(&self) -> Result<TaskSpec, TaskError> {
        let mut tables = self.tasks.clone();
        tables.robots.seed.get_or_insert(self.seed);
        TaskSpec::build(self.task, &tables)
    }

    /// The search core's part.
    pub fn search(&self) -> SearchConfig {
        SearchConfig {
            algorithm: self.algorithm,
            islands: self.islands,
            population: self.population,
            generations: self.generations,
            seed: self.seed,
            crossover: self.crossover.clone(),
            mutation: self.mutation.clone(),
            migration: self.migration.clone(),
            ga: self.ga.clone(),
            moga: self.moga.clone(),
            init: self.init.clone(),
            archive_capacity: self.archive_capacity,
        }
    }

    /// The configuration as TOML (what `config.toml` in a run directory holds).
    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self).expect("a RunConfig is always serialisable")
    }

    /// Hash of everything that decides a run's results: all fields but where
    /// evaluations run (`backend`, `evaluators`), which must not change them,
    /// and how many generations, which decides where the run stops but not
    /// what any generation holds (so `resume --generations` can extend a run).
    ///
    /// A run unlimited as the paper's planner (`[limits] joints = "none"`,
    /// the share 0.9) hashes without its `[limits]` table, as hoap-evo wrote
    /// such a run's config.toml while `none` was the default: the hash in the
    /// checkpoint of a run of that time still matches, and the run resumes.
    pub fn result_hash(&self) -> u64 {
        let mut c = self.clone();
        c.backend = BackendKind::Threads;
        c.evaluators = None;
        c.generations = 0;
        let mut text = c.to_toml();
        if c.tasks.limits == LimitsOptions::UNLIMITED {
            text = without_table(&text, TaskTables::LIMITS_TABLE);
        }
        hoap_tasks::fnv1a(text.as_bytes())
    }

    /// A run directory's configuration without a `[limits]` table was
    /// written while the default was `none`, when config.toml left the table
    /// out unless set: it was run unlimited, and is read so (with a note
    /// in the log). Every config.toml written since has the table.
    pub(crate) fn read_legacy_limits(&mut self, text: &str, file: &Path) {
        if !has_table(text, TaskTables::LIMITS_TABLE) {
            tracing::info!(
                "{}: no [limits] table: written before `hoap1` became the default, so run \
                 unlimited (joints = \"none\"), and read so",
                file.display()
            );
            self.tasks.limits = LimitsOptions::UNLIMITED;
        }
    }
}

/// Whether the TOML `text` has a top-level table `name`.
fn has_table(text: &str, name: &str) -> bool {
    DeTable::parse(text).is_ok_and(|root| root.get_ref().contains_key(name))
}

/// The TOML `text` (as [`RunConfig::to_toml`] writes it) without its
/// top-level table `[name]` (a table of plain values: it ends at the next
/// table's header) and the blank line before it.
fn without_table(text: &str, name: &str) -> String {
    let header = format!("\n[{name}]\n");
    let Some(start) = text.find(&header) else {
        return text.to_string();
    };
    let body = start + header.len();
    // `start` is the blank line's newline; `end` the next blank line's.
    let end = text[body..].find("\n[").map_or(text.len(), |i| body + i);
    format!("{}{}", &text[..start], &text[end..])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args() -> RunArgs {
        RunArgs {
            config: None,
            task: None,
            algorithm: None,
            islands: None,
            population: None,
            generations: None,
            evaluators: None,
            backend: None,
            seed: None,
            out: None,
            remote: crate::cli::ListenArgs {
                listen: None,
                await_remote: None,
                token_file: None,
            },
            stop_after: None,
        }
    }

    #[test]
    fn defaults_round_trip_through_toml() {
        let c = RunConfig::default();
        let back = RunConfig::parse(&c.to_toml(), Path::new("x.toml")).unwrap();
        assert_eq!(back, c);
        assert_eq!(RunConfig::parse("", Path::new("x.toml")).unwrap(), c);
    }

    #[test]
    fn unknown_field_names_file_line_and_field() {
        let text = "task = \"zdt1\"\n\n[crossover]\noperator = \"blx\"\nalpah = 0.3\n";
        let e = RunConfig::parse(text, Path::new("run.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("run.toml:5:"), "{e}");
        assert!(e.contains("alpah"), "{e}");
    }

    #[test]
    fn bad_value_names_its_line() {
        let e = RunConfig::parse("islands = 2\nalgorithm = \"pso\"\n", Path::new("c.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("c.toml:2:"), "{e}");
        assert!(e.contains("algorithm: "), "{e}");
        assert!(e.contains("pso"), "{e}");
    }

    #[test]
    fn type_errors_name_the_field_in_its_table() {
        let e = RunConfig::parse(
            "seed = 3
[kick]
v_limit_mps = \"fast\"
",
            Path::new("c.toml"),
        )
        .unwrap_err()
        .to_string();
        assert!(e.starts_with("c.toml:3:15: kick.v_limit_mps: "), "{e}");
    }

    #[test]
    fn the_limits_table_is_read_and_checked_with_its_place() {
        let c = RunConfig::parse(
            "seed = 3\n[limits]\njoints = \"hoap1\"\nshare = 0.8\n",
            Path::new("c.toml"),
        )
        .unwrap();
        assert_eq!(
            c.tasks.limits.joint_limits(),
            Some(hoap_pipeline::JointLimits { share: 0.8 })
        );
        assert_eq!(
            RunConfig::parse("seed = 3\n", Path::new("c.toml"))
                .unwrap()
                .tasks
                .limits
                .joint_limits(),
            Some(hoap_pipeline::JointLimits::HOAP1),
            "limited unless asked otherwise"
        );
        assert_eq!(
            RunConfig::parse(
                "seed = 3\n[limits]\njoints = \"none\"\n",
                Path::new("c.toml")
            )
            .unwrap()
            .tasks
            .limits
            .joint_limits(),
            None,
            "the paper's unlimited planner when asked"
        );
        let text = "seed = 3\n[limits]\njoints = \"hoap1\"\nshare = 1.5\n";
        let c = RunConfig::parse(text, Path::new("c.toml")).unwrap();
        let source = ConfigSource {
            file: Some(PathBuf::from("c.toml")),
            text: text.into(),
            flags: Vec::new(),
        };
        let e = c.validate(&source).unwrap_err().to_string();
        assert_eq!(e, "c.toml:4:9: limits.share: must lie in (0, 1]");
        let e = RunConfig::parse("[limits]\njoints = \"hoap2\"\n", Path::new("c.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("c.toml:2:"), "{e}");
        assert!(e.contains("limits.joints"), "{e}");
    }

    #[test]
    fn invalid_values_name_the_field_and_line_or_flag() {
        let source = ConfigSource {
            file: Some(PathBuf::from("c.toml")),
            text: "seed = 3\n[crossover]\nprobability = 2.0\n".into(),
            flags: vec!["population"],
        };
        let e = source
            .invalid("crossover.probability", "must lie in [0, 1]")
            .to_string();
        assert_eq!(e, "c.toml:3:15: crossover.probability: must lie in [0, 1]");
        let e = source
            .invalid("population", "must be at least 2")
            .to_string();
        assert_eq!(e, "command line: --population: must be at least 2");
    }

    #[test]
    fn flags_override_the_file() {
        let mut a = args();
        a.population = Some(30);
        a.task = Some(TaskKind::Zdt2);
        let mut c = RunConfig::parse("population = 4\nislands = 3\n", Path::new("c.toml")).unwrap();
        let set = c.apply_flags(&a);
        assert_eq!((c.population, c.islands, c.task), (30, 3, TaskKind::Zdt2));
        assert_eq!(set, vec!["task", "population"]);
    }

    fn scratch(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("hoap-evo-config-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("configs")).unwrap();
        dir
    }

    fn source_of(file: &Path) -> (RunConfig, ConfigSource) {
        let text = std::fs::read_to_string(file).unwrap();
        let config = RunConfig::parse(&text, file).unwrap();
        let source = ConfigSource {
            file: Some(file.to_path_buf()),
            text,
            flags: Vec::new(),
        };
        (config, source)
    }

    #[test]
    fn relative_paths_resolve_against_the_config_file() {
        let dir = scratch("relative");
        std::fs::write(dir.join("m.toml"), "").unwrap();
        let file = dir.join("configs/run.toml");
        std::fs::write(&file, "task = \"sit\"\n[sit]\nmotion = \"../m.toml\"\n").unwrap();
        let (mut c, source) = source_of(&file);
        c.resolve_paths(&source).unwrap();
        let want = std::fs::canonicalize(dir.join("m.toml")).unwrap();
        assert!(want.is_absolute());
        assert_eq!(c.tasks.sit.motion.as_deref(), Some(want.as_path()));
        assert_eq!(c.tasks.kick.motion, None);
        // The resolved configuration round-trips and resolves to itself.
        let again = RunConfig::parse(&c.to_toml(), Path::new("elsewhere/config.toml")).unwrap();
        let mut resolved = again.clone();
        resolved
            .resolve_paths(&ConfigSource {
                file: Some(PathBuf::from("elsewhere/config.toml")),
                ..ConfigSource::default()
            })
            .unwrap();
        assert_eq!(resolved, again);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_missing_file_names_the_config_file_line_and_field() {
        let dir = scratch("missing");
        let file = dir.join("configs/run.toml");
        std::fs::write(&file, "seed = 2\n[kick]\nmotion = \"nope.toml\"\n").unwrap();
        let (mut c, source) = source_of(&file);
        let e = c.resolve_paths(&source).unwrap_err().to_string();
        assert!(
            e.starts_with(&format!("{}:3:10: kick.motion: ", file.display())),
            "{e}"
        );
        assert!(e.contains("configs/nope.toml"), "{e}");
        assert!(
            e.contains("relative to the configuration file's directory"),
            "{e}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_run_directory_of_an_older_version_keeps_its_working_directory_paths() {
        let dir = scratch("legacy");
        let file = dir.join("configs/config.toml");
        // Relative to this crate's directory (the tests' working directory),
        // not to the config file.
        let legacy = "../models/motions/kick.toml";
        assert!(Path::new(legacy).is_file());
        std::fs::write(&file, format!("[kick]\nmotion = {legacy:?}\n")).unwrap();
        let (mut c, source) = source_of(&file);
        c.resolve_run_paths(&source).unwrap();
        assert_eq!(c.tasks.kick.motion.as_deref(), Some(Path::new(legacy)));
        // Any other configuration file refuses it.
        let e = c.resolve_paths(&source).unwrap_err().to_string();
        assert!(e.contains("kick.motion"), "{e}");
        // A path that names a file beside the config is resolved as usual.
        std::fs::write(dir.join("configs/m.toml"), "").unwrap();
        std::fs::write(&file, "[kick]\nmotion = \"m.toml\"\n").unwrap();
        let (mut c, source) = source_of(&file);
        c.resolve_run_paths(&source).unwrap();
        assert!(c.tasks.kick.motion.as_deref().unwrap().is_absolute());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// config.toml as hoap-evo wrote it before the tasks' tables moved to
    /// hoap-tasks (and before `[limits]` was written): read as a run
    /// directory's, it is the same text back with `[limits] joints = "none"`
    /// added, and a run's `result_hash` (in its checkpoint) is unchanged, so
    /// old runs resume, unlimited as they were run.
    #[test]
    fn config_toml_is_written_as_before() {
        for written in [WRITTEN_WITH_TABLES, WRITTEN_DEFAULT_TABLES] {
            let file = Path::new("config.toml");
            let mut c = RunConfig::parse(written, file).unwrap();
            assert_eq!(
                c.tasks.limits,
                LimitsOptions::default(),
                "a config file's default"
            );
            c.read_legacy_limits(written, file);
            assert_eq!(c.tasks.limits, LimitsOptions::UNLIMITED);
            let unlimited = "\n[limits]\njoints = \"none\"\nshare = 0.9\n";
            assert_eq!(c.to_toml(), format!("{written}{unlimited}"));
            let hashed = written.replace("generations = 1\n", "generations = 0\n");
            assert_eq!(c.result_hash(), hoap_tasks::fnv1a(hashed.as_bytes()));
            // Written back, it reads the same, and hashes the same.
            let again = c.to_toml();
            let mut back = RunConfig::parse(&again, file).unwrap();
            back.read_legacy_limits(&again, file);
            assert_eq!(back, c);
            assert_eq!(back.result_hash(), c.result_hash());
        }
        let c = RunConfig::parse(WRITTEN_WITH_TABLES, Path::new("config.toml")).unwrap();
        assert_eq!(c.tasks.zdt.genes, Some(12));
        assert_eq!(c.tasks.kick.v_limit_mps, 0.5);
        assert_eq!(c.tasks.sit.servo, hoap_tasks::ServoProfile::Paper);
    }

    const WRITTEN_WITH_TABLES: &str = r#"task = "zdt1"
algorithm = "moga"
islands = 2
population = 8
generations = 1
backend = "threads"
seed = 5
archive_capacity = 200

[crossover]
operator = "sbx"
probability = 0.9
blx_alpha = 0.5
sbx_eta = 15.0

[mutation]
operator = "polynomial"
polynomial_eta = 20.0
gaussian_sigma = 0.1

[migration]
topology = "ring"
interval = 5
migrants = 1
selection = "best"
replacement = "worst"

[ga]
elites = 1
tournament = 2

[moga]
selection = "roulette"

[init]
seeded_sigma = 0.05

[kick]
motion = "/m/kick.toml"
v_limit_mps = 0.5
servo = "paper"
ball = "toy"

[sit]
servo = "paper"

[zdt]
genes = 12
"#;

    const WRITTEN_DEFAULT_TABLES: &str = r#"task = "zdt2"
algorithm = "moga"
islands = 2
population = 8
generations = 1
backend = "threads"
seed = 1
archive_capacity = 200

[crossover]
operator = "sbx"
probability = 0.9
blx_alpha = 0.5
sbx_eta = 15.0

[mutation]
operator = "polynomial"
polynomial_eta = 20.0
gaussian_sigma = 0.1

[migration]
topology = "ring"
interval = 5
migrants = 1
selection = "best"
replacement = "worst"

[ga]
elites = 1
tournament = 2

[moga]
selection = "roulette"

[init]
seeded_sigma = 0.05

[kick]
v_limit_mps = 0.35
servo = "hoap1"
ball = "toy"

[sit]
servo = "hoap1"

[zdt]
"#;

    #[test]
    fn a_task_table_error_names_file_line_column_and_field() {
        let e = RunConfig::parse("[zdt]\ngenes = 3\nsize = 2\n", Path::new("c.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("c.toml:3:1: "), "{e}");
        assert!(e.contains("size"), "{e}");
        let c = RunConfig::parse("[kick]\nv_limit_mps = 0.0\n", Path::new("c.toml")).unwrap();
        let source = ConfigSource {
            file: Some(PathBuf::from("c.toml")),
            text: "[kick]\nv_limit_mps = 0.0\n".into(),
            flags: Vec::new(),
        };
        let e = c.validate(&source).unwrap_err().to_string();
        assert_eq!(e, "c.toml:2:15: kick.v_limit_mps: must lie in (0, 100] m/s");
        let text = "task = \"dtlz2\"\n[zdt]\ngenes = 2\n";
        let c = RunConfig::parse(text, Path::new("c.toml")).unwrap();
        let source = ConfigSource {
            file: Some(PathBuf::from("c.toml")),
            text: text.into(),
            flags: Vec::new(),
        };
        let e = c.validate(&source).unwrap_err().to_string();
        assert_eq!(
            e,
            "c.toml:3:9: zdt.genes: DTLZ2 with 3 objectives needs at least 3 genes"
        );
    }

    /// `[limits]` is always written: the default (`hoap1`) too, so that a
    /// config.toml without it can only be one written while the default
    /// was `none`. Limited and unlimited runs hash apart.
    #[test]
    fn the_limits_table_is_always_written_and_hashed() {
        let c = RunConfig::default();
        assert_eq!(
            c.tasks.limits.joint_limits(),
            Some(hoap_pipeline::JointLimits::HOAP1)
        );
        let text = c.to_toml();
        assert!(
            text.contains("\n[limits]\njoints = \"hoap1\"\nshare = 0.9\n"),
            "{text}"
        );
        let file = Path::new("config.toml");
        let mut back = RunConfig::parse(&text, file).unwrap();
        back.read_legacy_limits(&text, file);
        assert_eq!(
            back, c,
            "a run directory's config.toml reads back as written"
        );
        assert_eq!(back.result_hash(), c.result_hash());
        let mut none = c.clone();
        none.tasks.limits = LimitsOptions::UNLIMITED;
        assert_ne!(none.result_hash(), c.result_hash());
        let text = none.to_toml();
        assert!(text.contains("joints = \"none\""), "{text}");
        let mut back = RunConfig::parse(&text, file).unwrap();
        back.read_legacy_limits(&text, file);
        assert_eq!(back, none);
        assert_eq!(back.result_hash(), none.result_hash());
    }

    #[test]
    fn backend_and_evaluators_do_not_change_the_result_hash() {
        let a = RunConfig::default();
        let mut b = a.clone();
        b.backend = BackendKind::Threads;
        b.evaluators = Some(3);
        assert_eq!(a.result_hash(), b.result_hash());
        b.seed = 2;
        assert_ne!(a.result_hash(), b.result_hash());
    }
}
