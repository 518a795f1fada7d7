//! The islands of a running search, each going at its own pace: an island
//! breeds its next generation as soon as its own offspring are back (there is
//! no barrier between islands), and at a migration generation it waits only
//! for the emigrants of the islands that send to it.
//!
//! Every island draws from its own ChaCha8 stream (the seed's stream number
//! `island`), so what an island does depends only on the seed and on the
//! migrants it receives at fixed generations, never on the order in which
//! evaluations finish: the results are the same on any backend, with any
//! number of evaluators, whatever their speed. A generation of the whole
//! search is complete when every island has completed it; its snapshots
//! (population, algorithm state and stream of every island after survival
//! and migration, and its evaluated individuals) are what the engine reports
//! and checkpoints, while islands ahead of it keep going.

use std::collections::{BTreeMap, HashMap, VecDeque};

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::algorithm::Algorithm;
use super::engine::{RngState, SearchConfig, SearchState};
use super::island::{self, destinations};
use super::problem::{Individual, Problem};
use super::stop::{Interrupted, Stop};
use crate::backend::{Backend, BackendError};
use hoap_tasks::Evaluation;

/// Island `island`'s stream of a search seeded with `seed`: stream 0 is the
/// seed's own, so a one-island search draws what a single stream would.
pub(crate) fn island_rng(seed: u64, island: usize) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(island as u64);
    rng
}

/// One island after one of its generations.
#[derive(Clone, Debug)]
pub(crate) struct Snapshot<S> {
    pub generation: usize,
    pub population: Vec<Individual>,
    pub state: S,
    pub rng: RngState,
    /// The generation's evaluated individuals, in breeding order.
    pub evaluated: Vec<Individual>,
}

/// Where an island is within its current generation.
enum Phase {
    /// Ready to breed its next generation.
    Breed,
    /// Waiting for the results of its offspring.
    Evaluating {
        genomes: Vec<Vec<f64>>,
        results: Vec<Option<Evaluation>>,
        missing: usize,
    },
    /// Survived a migration generation and sent its emigrants; waiting for
    /// the emigrants of the islands that send to it.
    AwaitingMigrants {
        generation: usize,
        evaluated: Vec<Individual>,
    },
    /// Completed the search's last generation.
    Done,
}

struct Island<S> {
    /// Its last completed generation; none before its initial population.
    completed: Option<usize>,
    population: Vec<Individual>,
    state: Option<S>,
    rng: ChaCha8Rng,
    phase: Phase,
    /// Completed generations the whole search has not completed yet, oldest first.
    snapshots: VecDeque<Snapshot<S>>,
}

/// What the islands need of the engine.
pub(crate) struct Context<'a, A: Algorithm> {
    pub algorithm: &'a A,
    pub config: &'a SearchConfig,
    pub problem: &'a Problem,
    pub seed_genome: Option<&'a [f64]>,
}

impl<A: Algorithm> Context<'_, A> {
    /// Whether islands migrate after `generation`.
    pub(crate) fn migrates(&self, generation: usize) -> bool {
        let m = &self.config.migration;
        generation > 0
            && self.config.islands > 1
            && m.interval > 0
            && generation.is_multiple_of(m.interval)
    }
}

/// Every island of a running search.
pub(crate) struct Islands<S> {
    islands: Vec<Island<S>>,
    /// Emigrants sent after a generation, by (source, generation), with the
    /// number of destinations that have not taken them yet.
    outbox: BTreeMap<(usize, usize), (Vec<Individual>, usize)>,
    /// The island and offspring index of every ticket out with the backend.
    tickets: HashMap<u64, (usize, usize)>,
}

impl<S: Clone> Islands<S> {
    /// The islands as `state` (a completed generation of the whole search, or
    /// none) left them.
    pub(crate) fn from_state(state: &SearchState<S>, generations: usize) -> Self {
        let islands = state
            .rngs
            .iter()
            .enumerate()
            .map(|(i, rng)| Island {
                completed: state.generation,
                population: state.islands.get(i).cloned().unwrap_or_default(),
                state: state.island_states.get(i).cloned(),
                rng: rng.restore(),
                phase: if state.generation.is_some_and(|g| g >= generations) {
                    Phase::Done
                } else {
                    Phase::Breed
                },
                snapshots: VecDeque::new(),
            })
            .collect();
        Islands {
            islands,
            outbox: BTreeMap::new(),
            tickets: HashMap::new(),
        }
    }

    /// Jobs out with the backend.
    pub(crate) fn outstanding(&self) -> usize {
        self.tickets.len()
    }

    /// Breeds every island ready to, and submits its offspring.
    pub(crate) fn submit_ready<A: Algorithm<State = S>>(
        &mut self,
        cx: &Context<'_, A>,
        backend: &mut dyn Backend,
    ) -> Result<(), BackendError> {
        for i in 0..self.islands.len() {
            if !matches!(self.islands[i].phase, Phase::Breed) {
                continue;
            }
            let island = &mut self.islands[i];
            let genomes = match (&island.completed, &island.state) {
                (Some(_), Some(state)) => {
                    let asked = || backend.stop_requested();
                    cx.algorithm.breed(
                        &island.population,
                        state,
                        &mut island.rng,
                        Stop::new(&asked),
                    )?
                }
                _ => initial_genomes(cx, &mut island.rng),
            };
            let count = genomes.len();
            let first = if count > 0 {
                backend.submit(genomes.clone())?
            } else {
                0
            };
            for j in 0..count {
                self.tickets.insert(first + j as u64, (i, j));
            }
            self.islands[i].phase = Phase::Evaluating {
                genomes,
                results: vec![None; count],
                missing: count,
            };
            if count == 0 {
                let asked = || backend.stop_requested();
                self.evaluated(cx, i, Stop::new(&asked))?;
            }
        }
        Ok(())
    }

    /// Takes in the result of `ticket` (one of another search's is ignored);
    /// `Err(Interrupted)` if `stop` ends the survival it completes.
    pub(crate) fn place<A: Algorithm<State = S>>(
        &mut self,
        cx: &Context<'_, A>,
        ticket: u64,
        evaluation: Evaluation,
        stop: Stop<'_>,
    ) -> Result<(), Interrupted> {
        let Some((i, j)) = self.tickets.remove(&ticket) else {
            return Ok(());
        };
        let Phase::Evaluating {
            results, missing, ..
        } = &mut self.islands[i].phase
        else {
            return Ok(());
        };
        if results[j].is_none() {
            results[j] = Some(evaluation);
            *missing -= 1;
            if *missing == 0 {
                self.evaluated(cx, i, stop)?;
            }
        }
        Ok(())
    }

    /// The snapshots of generation `generation` of every island, once every
    /// island has completed it.
    pub(crate) fn take_generation(&mut self, generation: usize) -> Option<Vec<Snapshot<S>>> {
        let complete = self.islands.iter().all(|island| {
            island
                .snapshots
                .front()
                .is_some_and(|s| s.generation == generation)
        });
        complete.then(|| {
            self.islands
                .iter_mut()
                .map(|island| island.snapshots.pop_front().expect("checked above"))
                .collect()
        })
    }

    /// Island `i`'s offspring are all back: survival, then migration or completion.
    fn evaluated<A: Algorithm<State = S>>(
        &mut self,
        cx: &Context<'_, A>,
        i: usize,
        stop: Stop<'_>,
    ) -> Result<(), Interrupted> {
        let island = &mut self.islands[i];
        let Phase::Evaluating {
            genomes, results, ..
        } = std::mem::replace(&mut island.phase, Phase::Breed)
        else {
            unreachable!("an island is evaluated only while evaluating");
        };
        let offspring: Vec<Individual> = genomes
            .into_iter()
            .zip(results)
            .map(|(genes, e)| cx.problem.individual(genes, e.expect("every result is in")))
            .collect();
        let generation = match (island.completed, island.state.as_mut()) {
            (Some(g), Some(state)) => {
                let parents = std::mem::take(&mut island.population);
                island.population =
                    cx.algorithm
                        .survive(parents, offspring.clone(), state, stop)?;
                g + 1
            }
            _ => {
                island.state = Some(cx.algorithm.start(&offspring));
                island.population = offspring.clone();
                0
            }
        };
        let m = &cx.config.migration;
        if cx.migrates(generation) && m.migrants > 0 {
            let emigrants = island::emigrants(
                m,
                &island.population,
                |pop| cx.algorithm.order(pop),
                &mut island.rng,
            );
            let receivers = destinations(m.topology, i, cx.config.islands).len();
            self.outbox.insert((i, generation), (emigrants, receivers));
            self.islands[i].phase = Phase::AwaitingMigrants {
                generation,
                evaluated: offspring,
            };
            self.receive_migrants(cx);
        } else {
            self.complete(cx, i, generation, offspring);
        }
        Ok(())
    }

    /// Lets every island whose immigrants have all been sent take them in.
    fn receive_migrants<A: Algorithm<State = S>>(&mut self, cx: &Context<'_, A>) {
        let (k, m) = (cx.config.islands, &cx.config.migration);
        for i in 0..k {
            let Phase::AwaitingMigrants { generation, .. } = self.islands[i].phase else {
                continue;
            };
            let sources: Vec<usize> = (0..k)
                .filter(|&s| destinations(m.topology, s, k).contains(&i))
                .collect();
            if !sources
                .iter()
                .all(|&s| self.outbox.contains_key(&(s, generation)))
            {
                continue;
            }
            let mut arrivals = Vec::new();
            for s in sources {
                let entry = self
                    .outbox
                    .get_mut(&(s, generation))
                    .expect("checked above");
                arrivals.extend(entry.0.iter().cloned());
                entry.1 -= 1;
                if entry.1 == 0 {
                    self.outbox.remove(&(s, generation));
                }
            }
            let island = &mut self.islands[i];
            island::immigrate(
                m,
                &mut island.population,
                arrivals,
                |pop| cx.algorithm.order(pop),
                &mut island.rng,
            );
            let Phase::AwaitingMigrants { evaluated, .. } =
                std::mem::replace(&mut island.phase, Phase::Breed)
            else {
                unreachable!("matched above");
            };
            self.complete(cx, i, generation, evaluated);
        }
    }

    /// Island `i` completed `generation`: its snapshot, then its next generation or its end.
    fn complete<A: Algorithm<State = S>>(
        &mut self,
        cx: &Context<'_, A>,
        i: usize,
        generation: usize,
        evaluated: Vec<Individual>,
    ) {
        let island = &mut self.islands[i];
        island.snapshots.push_back(Snapshot {
            generation,
            population: island.population.clone(),
            state: island
                .state
                .clone()
                .expect("an evaluated island has a state"),
            rng: RngState::of(&island.rng),
            evaluated,
        });
        island.completed = Some(generation);
        island.phase = if generation >= cx.config.generations {
            Phase::Done
        } else {
            Phase::Breed
        };
    }
}

/// An island's initial genomes: the task's seed genome and noisy copies of
/// it, or uniform genes.
fn initial_genomes<A: Algorithm>(cx: &Context<'_, A>, rng: &mut ChaCha8Rng) -> Vec<Vec<f64>> {
    use super::operators::standard_normal;
    use rand::Rng;
    let (n, g) = (cx.config.population, cx.problem.gene_count);
    (0..n)
        .map(|j| match cx.seed_genome {
            Some(seed) if j == 0 => seed.to_vec(),
            Some(seed) => seed
                .iter()
                .map(|&x| (x + cx.config.init.seeded_sigma * standard_normal(rng)).clamp(0.0, 1.0))
                .collect(),
            None => (0..g).map(|_| rng.random::<f64>()).collect(),
        })
        .collect()
}
