//! Property-based fuzzing of the identification's inputs: the strain CSV reader
//! (`StrainData::parse`) and the experiment file (`IdentifyExperiment::parse`, then
//! `check_against` the full model). Strain files are generated at random (headers drawn from
//! the real column names and junk; cells of numbers, NaN, inf, empty, quoted, very long,
//! unicode; missing and extra cells; comment and blank lines; `\n`, `\r\n` and `\r` line
//! ends) or mutated from the real `data/strains/synthetic.csv` (lines deleted, duplicated,
//! swapped, cut, commented out; cells replaced, removed, inserted); experiment files are
//! mutated from `experiments/identify.json` (numbers, strings, nulls, deleted keys,
//! duplicated entries, swapped values). What is pinned: no input panics; every rejection is
//! an error whose message starts with the file's name and, for a strain file, names a line
//! of the file (and a bad cell of the real file is reported on its own line and column);
//! every case finishes within a wall-clock budget (2 s by default) and allocates at most a
//! memory budget (256 MiB by default, counted by this binary's global allocator). A case
//! past the hard time limit (15 x the budget) or the hard memory cap (4 x the budget) stops
//! the binary with the input printed on stderr. One more property pins that what `parse`
//! accepts, `to_csv` writes readably (it quotes a cell with a comma, quote, line break or a
//! leading `#`).
//!
//! The number of cases per property is `EXTENSOR_FUZZ_CASES` (default 256, about a second
//! in all); the seed is fixed (so CI always runs the same cases) unless `EXTENSOR_FUZZ_SEED`
//! is set to a number or to `random` (the seed of each property is printed with its
//! results, and with a failure); `EXTENSOR_FUZZ_BUDGET_MS` and `EXTENSOR_FUZZ_MEMORY_MB`
//! change the budgets. A long campaign (the slowest case and the largest allocation of each
//! property are printed with `--nocapture`):
//!
//! ```text
//! EXTENSOR_FUZZ_CASES=100000 EXTENSOR_FUZZ_SEED=random \
//!     cargo test -p extensor-identify --test fuzz_strains -- --nocapture
//! ```
//!
//! in the dev profile, which is optimised and keeps overflow checks and debug assertions (a
//! fuzzer wants them); `--release` runs faster but checks less.
//!
//! Failures are not persisted (`failure_persistence: None`, no `proptest-regressions/`
//! folder): a failure prints the shrunk input (the edits in words, and the panic's
//! location) and the seed, which reproduce it. The budget and mutation code is the same as
//! in `crates/model/tests/fuzz_inputs.rs`.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::{Cell, RefCell};
use std::collections::BTreeMap;
use std::io::Write;
use std::panic::AssertUnwindSafe;
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Mutex, OnceLock};
use std::time::{Duration, Instant};

use extensor_identify::{IdentifyError, IdentifyExperiment, StrainData};
use extensor_model::network::Model;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestCaseError, TestError, TestRunner};
use serde_json::Value;

const STRAINS: &str = include_str!("../../../data/strains/synthetic.csv");
const EXPERIMENT: &str = include_str!("../../../experiments/identify.json");

// ---------------------------------------------------------------------------------------
// Budgets: a counting allocator, a watchdog, and a runner that measures each case.
// ---------------------------------------------------------------------------------------

/// Counts the bytes each thread holds, and refuses an allocation that would take an armed
/// thread (one running a case) past its hard cap, after printing the case on stderr.
struct Counting;

thread_local! {
    static LIVE: Cell<isize> = const { Cell::new(0) };
    static PEAK: Cell<isize> = const { Cell::new(0) };
    /// Hard cap on `LIVE` while a case runs; 0 when no case runs.
    static CAP: Cell<isize> = const { Cell::new(0) };
    static REPORTING: Cell<bool> = const { Cell::new(false) };
    /// The running case, in words, for the hard-limit messages.
    static LABEL: RefCell<String> = const { RefCell::new(String::new()) };
    /// Where and why the running case panicked.
    static PANIC: RefCell<Option<String>> = const { RefCell::new(None) };
    static IN_CASE: Cell<bool> = const { Cell::new(false) };
}

fn reserve(bytes: usize) -> bool {
    let bytes = bytes as isize;
    let over = LIVE
        .try_with(|live| {
            let now = live.get().saturating_add(bytes);
            let cap = CAP.try_with(Cell::get).unwrap_or(0);
            if cap > 0 && now > cap && !REPORTING.try_with(Cell::get).unwrap_or(true) {
                return true;
            }
            live.set(now);
            let _ = PEAK.try_with(|p| p.set(p.get().max(now)));
            false
        })
        .unwrap_or(false);
    if over {
        let _ = REPORTING.try_with(|r| r.set(true));
        let _ = CAP.try_with(|c| c.set(0));
        let mut err = std::io::stderr();
        let _ = write!(
            err,
            "\nfuzz: a case tried to allocate {bytes} more bytes, past the hard memory cap of \
             {} MiB; the process stops. The case: ",
            hard_memory_cap() >> 20
        );
        let _ = LABEL.try_with(|l| {
            if let Ok(l) = l.try_borrow() {
                let _ = err.write_all(l.as_bytes());
            }
        });
        let _ = err.write_all(b"\n");
        return false;
    }
    true
}

fn release(bytes: usize) {
    let _ = LIVE.try_with(|live| live.set(live.get() - bytes as isize));
}

// SAFETY: every call is forwarded to the system allocator; the bookkeeping only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if !reserve(layout.size()) {
            return std::ptr::null_mut();
        }
        // SAFETY: forwarded unchanged.
        let p = unsafe { System.alloc(layout) };
        if p.is_null() {
            release(layout.size());
        }
        p
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        if !reserve(layout.size()) {
            return std::ptr::null_mut();
        }
        // SAFETY: forwarded unchanged.
        let p = unsafe { System.alloc_zeroed(layout) };
        if p.is_null() {
            release(layout.size());
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded unchanged.
        unsafe { System.dealloc(ptr, layout) };
        release(layout.size());
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let old = layout.size();
        if new_size > old && !reserve(new_size - old) {
            return std::ptr::null_mut();
        }
        // SAFETY: forwarded unchanged.
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if p.is_null() {
            if new_size > old {
                release(new_size - old);
            }
        } else if new_size < old {
            release(old - new_size);
        }
        p
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

fn env_u64(name: &str, default: u64) -> u64 {
    match std::env::var(name) {
        Ok(v) => v
            .trim()
            .parse()
            .unwrap_or_else(|_| panic!("{name}={v:?} is not a whole number")),
        Err(_) => default,
    }
}

/// Cases per property.
fn cases() -> u32 {
    env_u64("EXTENSOR_FUZZ_CASES", 256) as u32
}

/// Wall-clock budget of one case.
fn time_budget() -> Duration {
    Duration::from_millis(env_u64("EXTENSOR_FUZZ_BUDGET_MS", 2000))
}

/// Memory budget of one case (bytes allocated above what the thread held at its start).
fn memory_budget() -> usize {
    (env_u64("EXTENSOR_FUZZ_MEMORY_MB", 256) as usize) << 20
}

fn hard_memory_cap() -> usize {
    4 * memory_budget()
}

/// The seed of a property: fixed (from its name) unless `EXTENSOR_FUZZ_SEED` is a number
/// (that seed) or `random` (a fresh one, printed with the results so that it can be rerun).
fn seed(property: &str) -> u64 {
    match std::env::var("EXTENSOR_FUZZ_SEED") {
        Ok(v) if v == "random" => {
            use std::hash::{BuildHasher, Hasher};
            std::collections::hash_map::RandomState::new()
                .build_hasher()
                .finish()
        }
        Ok(v) => v
            .trim()
            .parse()
            .expect("EXTENSOR_FUZZ_SEED: a number or random"),
        Err(_) => property.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
            (h ^ b as u64).wrapping_mul(0x100_0000_01b3)
        }),
    }
}

type Running = BTreeMap<u64, (Instant, String)>;

fn running() -> &'static Mutex<Running> {
    static RUNNING: OnceLock<Mutex<Running>> = OnceLock::new();
    RUNNING.get_or_init(|| {
        // The watchdog: a case past the hard limit would never return, so stop the process
        // and say which case it was.
        std::thread::spawn(|| {
            let hard = time_budget() * 15;
            loop {
                std::thread::sleep(Duration::from_millis(100));
                let map = running().lock().unwrap_or_else(|e| e.into_inner());
                if let Some((_, (start, label))) =
                    map.iter().find(|(_, (start, _))| start.elapsed() > hard)
                {
                    let _ = writeln!(
                        std::io::stderr(),
                        "\nfuzz: a case has run for {:?}, past the hard limit of {hard:?}; the \
                         process stops. The case: {label}",
                        start.elapsed()
                    );
                    std::process::exit(3);
                }
            }
        });
        Mutex::new(BTreeMap::new())
    })
}

fn install_panic_hook() {
    static HOOK: OnceLock<()> = OnceLock::new();
    HOOK.get_or_init(|| {
        let default = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if IN_CASE.with(Cell::get) {
                let message = info
                    .payload()
                    .downcast_ref::<&str>()
                    .map(|s| s.to_string())
                    .or_else(|| info.payload().downcast_ref::<String>().cloned())
                    .unwrap_or_else(|| "(no message)".into());
                let location = info
                    .location()
                    .map(|l| format!("{}:{}:{}", l.file(), l.line(), l.column()))
                    .unwrap_or_default();
                PANIC.with(|p| *p.borrow_mut() = Some(format!("at {location}: {message}")));
            } else {
                default(info);
            }
        }));
    });
}

/// What one property saw: its slowest case and its largest allocation.
#[derive(Default)]
struct Record {
    /// Cases run, counting shrink steps.
    cases: u64,
    /// How the cases ended, by outcome.
    outcomes: BTreeMap<&'static str, u64>,
    slowest: (Duration, String),
    largest: (usize, String),
}

/// Runs one case within the budgets: a panic, a case slower than the time budget or one that
/// allocates more than the memory budget fails (and proptest shrinks it). `label` says in
/// words what the case is; the case returns how it ended (e.g. "refused", "solved"), or
/// why it breaks a property.
fn bounded(
    record: &Mutex<Record>,
    label: String,
    case: impl FnOnce() -> Result<&'static str, String>,
) -> Result<(), TestCaseError> {
    install_panic_hook();
    let id = {
        static NEXT: AtomicU64 = AtomicU64::new(0);
        NEXT.fetch_add(1, Ordering::Relaxed)
    };
    running()
        .lock()
        .unwrap()
        .insert(id, (Instant::now(), label.clone()));
    LABEL.with(|l| l.borrow_mut().clone_from(&label));
    PANIC.with(|p| *p.borrow_mut() = None);
    let base = LIVE.with(Cell::get);
    PEAK.with(|p| p.set(base));
    CAP.with(|c| c.set(base + hard_memory_cap() as isize));
    IN_CASE.with(|c| c.set(true));
    let start = Instant::now();
    let outcome = std::panic::catch_unwind(AssertUnwindSafe(case));
    let elapsed = start.elapsed();
    IN_CASE.with(|c| c.set(false));
    CAP.with(|c| c.set(0));
    let peak = (PEAK.with(Cell::get) - base).max(0) as usize;
    running().lock().unwrap().remove(&id);
    {
        let mut r = record.lock().unwrap();
        r.cases += 1;
        if elapsed > r.slowest.0 {
            r.slowest = (elapsed, label.clone());
        }
        if peak > r.largest.0 {
            r.largest = (peak, label.clone());
        }
        let tag = match &outcome {
            Ok(Ok(tag)) => tag,
            _ => "failed",
        };
        *r.outcomes.entry(tag).or_default() += 1;
    }
    match outcome {
        Err(_) => {
            let why = PANIC
                .with(|p| p.borrow_mut().take())
                .unwrap_or_else(|| "(unknown)".into());
            Err(TestCaseError::fail(format!(
                "PANIC {why}\n  input: {label}"
            )))
        }
        Ok(Err(why)) => Err(TestCaseError::fail(format!("{why}\n  input: {label}"))),
        Ok(Ok(_)) if elapsed > time_budget() => Err(TestCaseError::fail(format!(
            "took {elapsed:?}, over the budget of {:?}\n  input: {label}",
            time_budget()
        ))),
        Ok(Ok(_)) if peak > memory_budget() => Err(TestCaseError::fail(format!(
            "allocated {} MiB, over the budget of {} MiB\n  input: {label}",
            peak >> 20,
            memory_budget() >> 20
        ))),
        Ok(Ok(_)) => Ok(()),
    }
}

/// Runs `property` over `strategy` for the configured number of cases, prints what it saw
/// (shown with `--nocapture`), and fails with the shrunk input.
fn fuzz<S: Strategy>(
    name: &'static str,
    strategy: S,
    property: impl Fn(S::Value, &Mutex<Record>) -> Result<(), TestCaseError>,
) where
    S::Value: std::fmt::Debug,
{
    let seed = seed(name);
    let config = Config {
        cases: cases(),
        failure_persistence: None,
        max_shrink_iters: 2048,
        rng_seed: RngSeed::Fixed(seed),
        ..Config::default()
    };
    let mut runner = TestRunner::new(config);
    let record = Mutex::new(Record::default());
    let start = Instant::now();
    let result = runner.run(&strategy, |v| property(v, &record));
    let r = record.into_inner().unwrap();
    println!(
        "fuzz {name} (seed {seed}): {} runs (cases and shrink steps) in {:?} ({:?}); slowest \
         {:?}: {}; largest allocation {:.1} MiB: {}",
        r.cases,
        start.elapsed(),
        r.outcomes,
        r.slowest.0,
        r.slowest.1,
        r.largest.0 as f64 / 1048576.0,
        r.largest.1
    );
    match result {
        Ok(()) => {}
        Err(TestError::Fail(why, value)) => panic!(
            "fuzz {name} failed (EXTENSOR_FUZZ_SEED={seed} reruns it): {why}\n  minimal \
             generated value: {value:?}"
        ),
        Err(e) => panic!("fuzz {name}: {e}"),
    }
}

// ---------------------------------------------------------------------------------------
// JSON mutations.
// ---------------------------------------------------------------------------------------

/// A value put in place of another.
#[derive(Debug, Clone)]
enum Replacement {
    Number(f64),
    Integer(i64),
    Unsigned(u64),
    Text(String),
    /// A string taken from the document itself (its n-th string, cyclically): a name of
    /// another node, string, muscle, bone or obstacle.
    DocumentString(usize),
    Null,
    Bool(bool),
    EmptyArray,
    EmptyObject,
}

/// A change of a number that keeps it a number.
#[derive(Debug, Clone)]
enum NumberTweak {
    /// x -> x (1 + r) (rounded, for an integer).
    Relative(f64),
    /// x -> this (an integer if it is one).
    Set(f64),
    /// x -> this integer.
    Integer(i64),
}

/// A change of a string that keeps it a string.
#[derive(Debug, Clone)]
enum StringTweak {
    /// Another string of the document (its n-th, cyclically): a name of another node,
    /// string, muscle, bone or obstacle.
    Other(usize),
    Text(String),
}

/// One edit of a JSON document. A `Vec<usize>` is a random walk from the root: at each
/// level the n-th child (cyclically), down to a leaf or to `depth` levels.
#[derive(Debug, Clone)]
enum Mutation {
    /// Change the leaf at the end of the walk without changing its type: a number by
    /// `number`, a string by `string`, a bool flipped.
    Tweak {
        walk: Vec<usize>,
        number: NumberTweak,
        string: StringTweak,
    },
    Replace {
        walk: Vec<usize>,
        depth: usize,
        with: Replacement,
    },
    /// Multiply the number at the end of the walk.
    Scale { walk: Vec<usize>, factor: f64 },
    /// Remove the entry at the end of the walk from its object or array.
    Delete { walk: Vec<usize>, depth: usize },
    /// Insert a copy of the array entry at the end of the walk (or of its nearest array
    /// ancestor's entry) next to it.
    Duplicate { walk: Vec<usize>, depth: usize },
    /// Swap the values at the ends of two walks (neither inside the other).
    Swap { a: Vec<usize>, b: Vec<usize> },
    /// Add a key to the object at the end of the walk (or its nearest object ancestor).
    Insert {
        walk: Vec<usize>,
        key: String,
        with: Replacement,
    },
}

/// Numbers that break things: the extremes, the crate's limits and just past them.
const NASTY_NUMBERS: [f64; 26] = [
    1e308,
    -1e308,
    9.2e18,
    -9.2e18,
    1e9,
    1e8,
    1e6,
    1e4,
    10000.000001,
    9999.0,
    500.0,
    500.1,
    50.0,
    50.1,
    1e7,
    1.0000001e7,
    0.0,
    -0.0,
    -1.0,
    1e-300,
    -1e-300,
    5e-324,
    0.5,
    1.0,
    1e-9,
    -0.9,
];

fn number() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => prop::sample::select(NASTY_NUMBERS.to_vec()),
        2 => -200.0f64..200.0,
        1 => -1.0f64..1.0,
        1 => prop::num::f64::NORMAL | prop::num::f64::ZERO | prop::num::f64::SUBNORMAL,
    ]
}

fn text() -> impl Strategy<Value = String> {
    prop_oneof![
        prop::sample::select(vec![
            "",
            "x",
            "ground",
            "metacarpal",
            "proximal",
            "middle",
            "distal",
            "EDC",
            "UI",
            "FDP",
            "extensor-model/1",
            "extensor-scene/1",
            "extensor-skeleton/1",
            "extensor-params/1",
            "sphere",
            "cylinder",
            "b",
            "pulley_b",
            "mcp_head",
            "NaN",
            "1e308",
            "ñ",
            "😀",
            "\u{0}",
            "a\"b",
            "../../etc/passwd",
        ])
        .prop_map(str::to_string),
        "[a-z_.]{1,12}",
        "\\PC{0,20}",
        (1usize..20_000).prop_map(|n| "z".repeat(n)),
    ]
}

fn replacement() -> impl Strategy<Value = Replacement> {
    prop_oneof![
        6 => number().prop_map(Replacement::Number),
        2 => prop_oneof![
            prop::sample::select(vec![0i64, 1, 2, 3, -1, 4, 5, 100, 1000, 4_294_967_296, i64::MAX, i64::MIN]),
            0i64..400,
        ]
        .prop_map(Replacement::Integer),
        1 => Just(Replacement::Unsigned(u64::MAX)),
        2 => text().prop_map(Replacement::Text),
        3 => any::<usize>().prop_map(Replacement::DocumentString),
        1 => Just(Replacement::Null),
        1 => any::<bool>().prop_map(Replacement::Bool),
        1 => Just(Replacement::EmptyArray),
        1 => Just(Replacement::EmptyObject),
    ]
}

fn walk() -> impl Strategy<Value = Vec<usize>> {
    prop::collection::vec(any::<usize>(), 8)
}

/// Depth of a walk: mostly down to a leaf, sometimes stopping at an object or array.
fn depth() -> impl Strategy<Value = usize> {
    prop_oneof![3 => Just(usize::MAX), 1 => 1usize..5]
}

fn number_tweak() -> impl Strategy<Value = NumberTweak> {
    prop_oneof![
        3 => prop_oneof![
            3 => -0.1f64..0.1,
            2 => -1.0f64..1.0,
            1 => prop::sample::select(vec![-1.0, -2.0, 1e-12, 1e3, 1e6]),
        ]
        .prop_map(NumberTweak::Relative),
        2 => number().prop_map(NumberTweak::Set),
        1 => prop_oneof![
            prop::sample::select(vec![0i64, 1, -1, 4_294_967_296, i64::MAX, i64::MIN]),
            0i64..400,
        ]
        .prop_map(NumberTweak::Integer),
    ]
}

fn string_tweak() -> impl Strategy<Value = StringTweak> {
    prop_oneof![
        3 => any::<usize>().prop_map(StringTweak::Other),
        1 => text().prop_map(StringTweak::Text),
    ]
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        12 => (walk(), number_tweak(), string_tweak())
            .prop_map(|(walk, number, string)| Mutation::Tweak { walk, number, string }),
        3 => (walk(), depth(), replacement())
            .prop_map(|(walk, depth, with)| Mutation::Replace { walk, depth, with }),
        3 => (walk(), prop::sample::select(vec![1e3, 1e6, 1e12, -1.0, 1e-6, 1.5, 0.99, 100.0]))
            .prop_map(|(walk, factor)| Mutation::Scale { walk, factor }),
        3 => (walk(), depth()).prop_map(|(walk, depth)| Mutation::Delete { walk, depth }),
        2 => (walk(), depth()).prop_map(|(walk, depth)| Mutation::Duplicate { walk, depth }),
        2 => (walk(), walk()).prop_map(|(a, b)| Mutation::Swap { a, b }),
        1 => (
            walk(),
            prop::sample::select(vec![
                "fixed", "rest_length", "pre_strain", "element_length", "obstacles", "fiber",
                "head_radius", "solution", "extra", "body", "note",
            ]),
            replacement(),
        )
            .prop_map(|(walk, key, with)| Mutation::Insert { walk, key: key.into(), with }),
    ]
}

fn mutations() -> impl Strategy<Value = Vec<Mutation>> {
    prop::collection::vec(mutation(), 1..=3)
}

/// A JSON pointer segment for `key`.
fn escape(key: &str) -> String {
    key.replace('~', "~0").replace('/', "~1")
}

/// The JSON pointers along a walk (the root's is "").
fn pointers(doc: &Value, walk: &[usize], depth: usize) -> Vec<String> {
    let mut out = vec![String::new()];
    let mut v = doc;
    for &step in walk.iter().take(depth.max(1)) {
        let here = out.last().unwrap().clone();
        v = match v {
            Value::Object(m) if !m.is_empty() => {
                let (k, child) = m.iter().nth(step % m.len()).unwrap();
                out.push(format!("{here}/{}", escape(k)));
                child
            }
            Value::Array(a) if !a.is_empty() => {
                let i = step % a.len();
                out.push(format!("{here}/{i}"));
                &a[i]
            }
            _ => break,
        };
    }
    out
}

fn strings_of(v: &Value, out: &mut Vec<String>) {
    match v {
        Value::String(s) => out.push(s.clone()),
        Value::Array(a) => a.iter().for_each(|x| strings_of(x, out)),
        Value::Object(m) => m.values().for_each(|x| strings_of(x, out)),
        _ => {}
    }
}

fn value_of(doc: &Value, with: &Replacement) -> Value {
    match with {
        Replacement::Number(x) => Value::from(*x),
        Replacement::Integer(i) => Value::from(*i),
        Replacement::Unsigned(u) => Value::from(*u),
        Replacement::Text(s) => Value::from(s.as_str()),
        Replacement::DocumentString(n) => {
            let mut all = Vec::new();
            strings_of(doc, &mut all);
            if all.is_empty() {
                Value::Null
            } else {
                Value::from(all[n % all.len()].as_str())
            }
        }
        Replacement::Null => Value::Null,
        Replacement::Bool(b) => Value::Bool(*b),
        Replacement::EmptyArray => Value::Array(vec![]),
        Replacement::EmptyObject => Value::Object(Default::default()),
    }
}

/// The largest char boundary of `s` at or before `i` (its length if `i` is past the end).
fn boundary(s: &str, i: usize) -> usize {
    let mut i = i.min(s.len());
    while !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// A short form of a value for the descriptions.
fn short(v: &Value) -> String {
    let s = v.to_string();
    if s.len() > 60 {
        format!("{}... ({} chars)", &s[..boundary(&s, 60)], s.len())
    } else {
        s
    }
}

/// Splits a pointer into its parent's pointer and its last segment.
fn split(pointer: &str) -> Option<(&str, &str)> {
    pointer
        .rfind('/')
        .map(|i| (&pointer[..i], &pointer[i + 1..]))
}

/// Applies `m` to `doc`; returns what it did, in words (None if it did nothing).
fn apply(doc: &mut Value, m: &Mutation) -> Option<String> {
    match m {
        Mutation::Tweak {
            walk,
            number,
            string,
        } => {
            let p = pointers(doc, walk, usize::MAX).pop()?;
            let old = doc.pointer(&p)?;
            let new = match (old, number, string) {
                (Value::Number(n), t, _) => {
                    let x = n.as_f64()?;
                    let integral = n.is_i64() || n.is_u64();
                    match t {
                        NumberTweak::Relative(r) if integral => {
                            Value::from((x * (1.0 + r)).round() as i64)
                        }
                        NumberTweak::Relative(r) => Value::from(x * (1.0 + r)),
                        NumberTweak::Set(v) if integral && v.fract() == 0.0 && v.abs() < 9e18 => {
                            Value::from(*v as i64)
                        }
                        NumberTweak::Set(v) => Value::from(*v),
                        NumberTweak::Integer(i) => Value::from(*i),
                    }
                }
                (Value::String(_), _, StringTweak::Other(n)) => {
                    value_of(doc, &Replacement::DocumentString(*n))
                }
                (Value::String(_), _, StringTweak::Text(t)) => Value::from(t.as_str()),
                (Value::Bool(b), _, _) => Value::Bool(!b),
                _ => return None,
            };
            let desc = format!("{p} = {}", short(&new));
            *doc.pointer_mut(&p)? = new;
            Some(desc)
        }
        Mutation::Replace { walk, depth, with } => {
            let p = pointers(doc, walk, *depth).pop()?;
            if p.is_empty() {
                return None;
            }
            let new = value_of(doc, with);
            let desc = format!("{p} = {}", short(&new));
            *doc.pointer_mut(&p)? = new;
            Some(desc)
        }
        Mutation::Scale { walk, factor } => {
            let p = pointers(doc, walk, usize::MAX).pop()?;
            let target = doc.pointer_mut(&p)?;
            let x = target.as_f64()?;
            let new = Value::from(x * factor);
            let desc = format!("{p} = {x} * {factor} = {}", short(&new));
            *target = new;
            Some(desc)
        }
        Mutation::Delete { walk, depth } => {
            let p = pointers(doc, walk, *depth).pop()?;
            let (parent, last) = split(&p)?;
            match doc.pointer_mut(parent)? {
                Value::Object(map) => {
                    let key = last.replace("~1", "/").replace("~0", "~");
                    map.remove(&key)?;
                }
                Value::Array(a) => {
                    a.remove(last.parse().ok()?);
                }
                _ => return None,
            }
            Some(format!("delete {p}"))
        }
        Mutation::Duplicate { walk, depth } => {
            let all = pointers(doc, walk, *depth);
            // The deepest entry whose parent is an array.
            let p = all.iter().rev().find(|p| {
                split(p).is_some_and(|(parent, _)| doc.pointer(parent).is_some_and(Value::is_array))
            })?;
            let (parent, last) = split(p)?;
            let i: usize = last.parse().ok()?;
            let copy = doc.pointer(p)?.clone();
            doc.pointer_mut(parent)?.as_array_mut()?.insert(i + 1, copy);
            Some(format!("duplicate {p}"))
        }
        Mutation::Swap { a, b } => {
            let pa = pointers(doc, a, usize::MAX).pop()?;
            let pb = pointers(doc, b, usize::MAX).pop()?;
            if pa.is_empty() || pb.is_empty() || pa.starts_with(&pb) || pb.starts_with(&pa) {
                return None;
            }
            let va = doc.pointer(&pa)?.clone();
            let vb = doc.pointer(&pb)?.clone();
            if va == vb {
                return None;
            }
            *doc.pointer_mut(&pa)? = vb;
            *doc.pointer_mut(&pb)? = va;
            Some(format!("swap {pa} and {pb}"))
        }
        Mutation::Insert { walk, key, with } => {
            let all = pointers(doc, walk, usize::MAX);
            let p = all
                .iter()
                .rev()
                .find(|p| doc.pointer(p).is_some_and(Value::is_object))?
                .clone();
            let new = value_of(doc, with);
            let desc = format!("{p}/{key} = {}", short(&new));
            doc.pointer_mut(&p)?
                .as_object_mut()?
                .insert(key.clone(), new);
            Some(desc)
        }
    }
}

/// Applies every mutation; returns the document and what was done, in words.
fn mutate(doc: &Value, ms: &[Mutation]) -> (Value, String) {
    let mut doc = doc.clone();
    let done: Vec<String> = ms.iter().filter_map(|m| apply(&mut doc, m)).collect();
    let desc = if done.is_empty() {
        "(unchanged)".to_string()
    } else {
        done.join("; ")
    };
    (doc, desc)
}

// ---------------------------------------------------------------------------------------
// Strain files.
// ---------------------------------------------------------------------------------------

/// The name the strain files are parsed under.
const FILE: &str = "strains.csv";

/// The muscles of the full model: its force columns.
const MUSCLES: [&str; 6] = ["EDC", "UI", "RI", "LU", "FDS", "FDP"];

/// Every column a strain file may have (with the full model's muscles).
const COLUMNS: [&str; 15] = [
    "condition",
    "mcp_deg",
    "pip_deg",
    "dip_deg",
    "abd_deg",
    "EDC_n",
    "UI_n",
    "RI_n",
    "LU_n",
    "FDS_n",
    "FDP_n",
    "structure",
    "strain",
    "sd",
    "n_specimens",
];

/// Column names a strain file must refuse.
const JUNK_COLUMNS: [&str; 14] = [
    "",
    "x",
    "edc_n",
    "EDC",
    "strain ",
    " condition",
    "\"strain\"",
    "\"con\"\"dition\"",
    "ñ_n",
    "_n",
    "Strain",
    "#comment",
    "FOO_n",
    "\"condition,strain\"",
];

fn model() -> &'static Model {
    static MODEL: OnceLock<Model> = OnceLock::new();
    MODEL.get_or_init(|| {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/models");
        Model::load(&dir.join("full.json")).expect("the full model loads")
    })
}

/// The structures of the full model.
fn structures() -> &'static [&'static str] {
    static NAMES: OnceLock<Vec<&'static str>> = OnceLock::new();
    NAMES.get_or_init(|| {
        let mut v: Vec<&'static str> = model()
            .file
            .strings
            .iter()
            .map(|s| &*s.structure.clone().leak())
            .collect();
        v.sort();
        v.dedup();
        v
    })
}

/// A cell that may break a strain file: numbers in every format, non-numbers, quotes,
/// unicode, very long cells.
fn junk_cell() -> impl Strategy<Value = String> {
    prop_oneof![
        3 => prop::sample::select(vec![
            "NaN", "nan", "inf", "-inf", "infinity", "1e309", "-1e309", "-0", "", " ", "+3",
            "0x10", "1_000", "\"3,5\"", "\"2.9\"", "\"a\"\"b\"", "\"unterminated", "4294967296",
            "4294967295", "1.5", "0", "-1", "1", "7", "5e-324", "1e-300", "0.99999999999",
            "-0.99999999999", "1e4", "10000.1", "110", "110.0000001", "#", "\u{feff}1", "\"\"",
            "a\"b", "c1", "c2", "extensor_medial_band", "no_such_structure", "EDC_n",
        ])
        .prop_map(str::to_string),
        2 => (-200.0f64..200.0).prop_map(|v| format!("{v}")),
        2 => (-1.5f64..1.5).prop_map(|v| format!("{v:e}")),
        1 => any::<f64>().prop_map(|v| format!("{v}")),
        1 => any::<u64>().prop_map(|v| v.to_string()),
        1 => "\\PC{0,12}",
        1 => "[ -~]{0,8}",
        1 => (1usize..100_000).prop_map(|n| "9".repeat(n)),
        1 => (1usize..100_000).prop_map(|n| format!("\"{}\"", "x,".repeat(n))),
    ]
}

/// One measurement of a generated strain file: its condition (0-3; each condition has one
/// posture and one set of forces, so rows of one condition agree), its structure, strain,
/// sd and number of specimens, the cells replaced by junk (by column, cyclically), and how
/// many cells it lacks (< 0) or has too many (> 0).
#[derive(Debug, Clone)]
struct Row {
    condition: usize,
    structure: usize,
    strain: f64,
    sd: f64,
    specimens: u32,
    junk: Vec<(usize, String)>,
    extra: i32,
}

/// A generated strain file.
#[derive(Debug, Clone)]
struct RandomCsv {
    bom: bool,
    eol: &'static str,
    header: Vec<String>,
    /// The ids of the four conditions, as written (quoted or not).
    ids: Vec<String>,
    rows: Vec<Row>,
    /// Comment, blank and indented lines, inserted before the n-th line (cyclically).
    comments: Vec<(usize, String)>,
}

const POSTURES: [[f64; 4]; 4] = [
    [10.0, 10.0, 10.0, 0.0],
    [45.0, 45.0, 10.0, 0.0],
    [90.0, 90.0, 80.0, 0.0],
    [-45.0, 120.0, -30.0, 30.0],
];

impl RandomCsv {
    fn cell(&self, row: &Row, column: &str) -> String {
        let c = row.condition;
        let angle = |k: usize| format!("{}", POSTURES[c][k]);
        match column {
            "condition" => self.ids[c].clone(),
            "mcp_deg" => angle(0),
            "pip_deg" => angle(1),
            "dip_deg" => angle(2),
            "abd_deg" => angle(3),
            "structure" => structures()[row.structure % structures().len()].to_string(),
            "strain" => format!("{:e}", row.strain),
            "sd" => format!("{}", row.sd),
            "n_specimens" => row.specimens.to_string(),
            m if m.ends_with("_n") => {
                let k = MUSCLES.iter().position(|x| m.starts_with(x)).unwrap_or(0);
                format!("{}", if (c + k).is_multiple_of(3) { 0.0 } else { 2.9 })
            }
            _ => "?".into(),
        }
    }

    fn render(&self) -> String {
        let mut lines = vec![self.header.join(",")];
        for row in &self.rows {
            let mut cells: Vec<String> = self.header.iter().map(|h| self.cell(row, h)).collect();
            for (col, junk) in &row.junk {
                if !cells.is_empty() {
                    let n = cells.len();
                    cells[col % n] = junk.clone();
                }
            }
            let want = (cells.len() as i64 + row.extra as i64).max(0) as usize;
            cells.resize(want, "1".into());
            lines.push(cells.join(","));
        }
        for (at, c) in &self.comments {
            let at = at % (lines.len() + 1);
            lines.insert(at, c.clone());
        }
        let mut text = if self.bom {
            "\u{feff}".to_string()
        } else {
            String::new()
        };
        text.push_str(&lines.join(self.eol));
        text.push_str(self.eol);
        text
    }
}

fn header() -> impl Strategy<Value = Vec<String>> {
    let all: Vec<String> = COLUMNS.iter().map(|s| s.to_string()).collect();
    let required: Vec<String> = [
        "condition",
        "mcp_deg",
        "pip_deg",
        "dip_deg",
        "structure",
        "strain",
    ]
    .map(String::from)
    .to_vec();
    let optional: Vec<String> = all
        .iter()
        .filter(|c| !required.contains(c))
        .cloned()
        .collect();
    let any_name = prop::sample::select(
        COLUMNS
            .iter()
            .chain(JUNK_COLUMNS.iter())
            .map(|s| s.to_string())
            .collect::<Vec<_>>(),
    );
    prop_oneof![
        // Every column, in any order.
        6 => Just(all).prop_shuffle(),
        // The required ones and some optional ones, in any order.
        4 => prop::sample::subsequence(optional, 0..=9)
            .prop_map(move |opt| [required.clone(), opt].concat())
            .prop_shuffle(),
        // Anything.
        1 => prop::collection::vec(any_name, 0..18),
    ]
}

fn row() -> impl Strategy<Value = Row> {
    (
        0usize..4,
        any::<usize>(),
        prop_oneof![8 => -0.05f64..0.05, 1 => -1.5f64..1.5],
        prop_oneof![8 => 1e-4f64..0.01, 1 => -0.01f64..0.01],
        prop_oneof![8 => 1u32..10, 1 => any::<u32>()],
        prop_oneof![
            8 => Just(vec![]),
            1 => prop::collection::vec((any::<usize>(), junk_cell()), 1..=2),
        ],
        prop_oneof![80 => Just(0i32), 1 => -2i32..=2, 1 => Just(-100)],
    )
        .prop_map(
            |(condition, structure, strain, sd, specimens, junk, extra)| Row {
                condition,
                structure,
                strain,
                sd,
                specimens,
                junk,
                extra,
            },
        )
}

fn random_csv() -> impl Strategy<Value = RandomCsv> {
    (
        prop::bool::weighted(0.1),
        prop::sample::select(vec!["\n", "\n", "\n", "\r\n", "\r"]),
        header(),
        prop_oneof![
            6 => Just(vec!["c0".to_string(), "c1".into(), "c2".into(), "c3".into()]),
            1 => prop::collection::vec(
                prop::sample::select(vec![
                    "c0", "c1", "\"a,b\"", "\"#x\"", "\"a\"\"b\"", "\"x\ny\"", "ñ", "\" padded \"",
                    "x y", "\"\"",
                ])
                .prop_map(str::to_string),
                4,
            ),
        ],
        prop::collection::vec(row(), 0..12),
        prop::collection::vec(
            (
                any::<usize>(),
                prop::sample::select(vec![
                    "# source: fuzz",
                    "# synthetic: true",
                    "#",
                    "  # indented, so not a comment",
                    "",
                    "   ",
                    "#key:value:more",
                    "# ñ: 😀",
                    "#condition,mcp_deg",
                ])
                .prop_map(str::to_string),
            ),
            0..4,
        ),
    )
        .prop_map(|(bom, eol, header, ids, rows, comments)| RandomCsv {
            bom,
            eol,
            header,
            ids,
            rows,
            comments,
        })
}

/// The largest line number a message about `text` may name (lines end at `\n`, `\r\n` or
/// `\r`).
fn last_line(text: &str) -> u64 {
    let breaks = text.replace("\r\n", "\n").matches(['\n', '\r']).count();
    breaks as u64 + 1
}

/// Parses a strain file: a rejection must be a data error that names the file and a line
/// of it; what is accepted must hold only acceptable values and survive `to_csv`.
fn check_parse(text: &str) -> Result<&'static str, String> {
    match StrainData::parse(text, FILE, structures(), &MUSCLES) {
        Ok(data) => {
            if data.rows.is_empty() {
                return Err("accepted a file without rows".into());
            }
            for r in &data.rows {
                let ok = r.condition < data.conditions.len()
                    && r.strain > -1.0
                    && r.strain < 1.0
                    && r.sd.is_none_or(|s| s > 0.0 && s.is_finite())
                    && r.specimens.is_none_or(|n| n >= 1)
                    && structures().contains(&r.structure.as_str())
                    && r.line >= 1
                    && r.line <= last_line(text);
                if !ok {
                    return Err(format!("accepted a bad row {r:?}"));
                }
            }
            for c in &data.conditions {
                if c.posture.check().is_err() || c.loads.values().any(|f| f.is_nan() || *f < 0.0) {
                    return Err(format!("accepted a bad condition {c:?}"));
                }
            }
            Ok("parsed")
        }
        Err(e @ IdentifyError::Data { .. }) => {
            let IdentifyError::Data { file, line, .. } = &e else {
                unreachable!()
            };
            let message = e.to_string();
            if file != FILE || !message.starts_with(&format!("{FILE}: line {line}")) {
                return Err(format!(
                    "the error {message:?} does not start with the file and line"
                ));
            }
            if *line > last_line(text) {
                return Err(format!(
                    "the error {message:?} names line {line}, past the file's last line {}",
                    last_line(text)
                ));
            }
            Ok("refused")
        }
        Err(e) => Err(format!("a rejection that is not a data error: {e}")),
    }
}

#[test]
fn the_real_strain_file_parses() {
    let data = StrainData::parse(STRAINS, FILE, structures(), &MUSCLES).unwrap();
    assert_eq!(data.rows.len(), 90);
}

#[test]
fn random_strain_files_parse_or_are_refused() {
    model();
    fuzz("random strain files", random_csv(), |csv, record| {
        let text = csv.render();
        let label = format!("strain file {:?}", short_text(&text));
        bounded(record, label, || check_parse(&text))
    });
}

/// A text for the descriptions: itself if short, else its start, its length and a hash.
fn short_text(text: &str) -> String {
    if text.len() <= 2000 {
        text.to_string()
    } else {
        format!(
            "{}... ({} bytes)",
            &text[..boundary(text, 2000)],
            text.len()
        )
    }
}

/// What `to_csv` writes of an accepted file, `parse` reads back the same (conditions,
/// measurements, comments and metadata; line numbers move, as `to_csv` puts the comments
/// first).
fn check_round_trip(text: &str) -> Result<&'static str, String> {
    let Ok(data) = StrainData::parse(text, FILE, structures(), &MUSCLES) else {
        return Ok("refused");
    };
    let written = data.to_csv(&MUSCLES);
    let back = StrainData::parse(&written, FILE, structures(), &MUSCLES).map_err(|e| {
        format!(
            "to_csv wrote {:?}, which reads as: {e}",
            short_text(&written)
        )
    })?;
    let key = |d: &StrainData| {
        let rows: Vec<_> = d
            .rows
            .iter()
            .map(|r| {
                (
                    r.condition,
                    r.structure.clone(),
                    r.strain,
                    r.sd,
                    r.specimens,
                )
            })
            .collect();
        (
            d.conditions.clone(),
            rows,
            d.comments.clone(),
            d.metadata.clone(),
        )
    };
    if key(&data) == key(&back) {
        Ok("read back")
    } else {
        Err(format!(
            "to_csv wrote {:?}, which reads back different",
            short_text(&written)
        ))
    }
}

#[test]
fn accepted_strain_files_survive_to_csv() {
    model();
    fuzz("to_csv round trip", random_csv(), |csv, record| {
        let text = csv.render();
        let label = format!("strain file {:?}", short_text(&text));
        bounded(record, label, || check_round_trip(&text))
    });
}

/// An edit of a text file, by lines and by comma-separated cells (indices cyclic).
#[derive(Debug, Clone)]
enum CsvEdit {
    DeleteLine(usize),
    DuplicateLine(usize),
    SwapLines(usize, usize),
    CommentOut(usize),
    JoinWithNext(usize),
    /// Cut the line at a byte (at a char boundary).
    Truncate(usize, usize),
    InsertText(usize, usize, String),
    SetCell(usize, usize, String),
    DeleteCell(usize, usize),
    InsertCell(usize, usize, String),
}

fn csv_edit() -> impl Strategy<Value = CsvEdit> {
    let line = any::<usize>;
    prop_oneof![
        2 => line().prop_map(CsvEdit::DeleteLine),
        2 => line().prop_map(CsvEdit::DuplicateLine),
        1 => (line(), line()).prop_map(|(a, b)| CsvEdit::SwapLines(a, b)),
        1 => line().prop_map(CsvEdit::CommentOut),
        1 => line().prop_map(CsvEdit::JoinWithNext),
        1 => (line(), any::<usize>()).prop_map(|(l, k)| CsvEdit::Truncate(l, k)),
        1 => (line(), any::<usize>(), prop_oneof![
            prop::sample::select(vec![",", "\"", "\n", "\r", "#", " ", ",,", "\u{0}"])
                .prop_map(str::to_string),
            "\\PC{1,6}",
        ])
            .prop_map(|(l, k, s)| CsvEdit::InsertText(l, k, s)),
        6 => (line(), any::<usize>(), junk_cell()).prop_map(|(l, c, s)| CsvEdit::SetCell(l, c, s)),
        1 => (line(), any::<usize>()).prop_map(|(l, c)| CsvEdit::DeleteCell(l, c)),
        1 => (line(), any::<usize>(), junk_cell()).prop_map(|(l, c, s)| CsvEdit::InsertCell(l, c, s)),
    ]
}

/// Applies the edits to `text`; returns the new text and what was done, in words.
fn edit_csv(text: &str, edits: &[CsvEdit]) -> (String, String) {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let mut done = Vec::new();
    for e in edits {
        if lines.is_empty() {
            break;
        }
        let n = lines.len();
        match e {
            CsvEdit::DeleteLine(l) => {
                lines.remove(l % n);
                done.push(format!("delete line {}", l % n + 1));
            }
            CsvEdit::DuplicateLine(l) => {
                let copy = lines[l % n].clone();
                lines.insert(l % n, copy);
                done.push(format!("duplicate line {}", l % n + 1));
            }
            CsvEdit::SwapLines(a, b) => {
                lines.swap(a % n, b % n);
                done.push(format!("swap lines {} and {}", a % n + 1, b % n + 1));
            }
            CsvEdit::CommentOut(l) => {
                lines[l % n].insert(0, '#');
                done.push(format!("comment out line {}", l % n + 1));
            }
            CsvEdit::JoinWithNext(l) => {
                if l % n + 1 < n {
                    let next = lines.remove(l % n + 1);
                    lines[l % n].push_str(&next);
                    done.push(format!("join lines {} and {}", l % n + 1, l % n + 2));
                }
            }
            CsvEdit::Truncate(l, k) => {
                let line = &mut lines[l % n];
                let at = boundary(line, k % (line.len() + 1));
                line.truncate(at);
                done.push(format!("cut line {} at byte {at}", l % n + 1));
            }
            CsvEdit::InsertText(l, k, s) => {
                let line = &mut lines[l % n];
                let at = boundary(line, k % (line.len() + 1));
                line.insert_str(at, s);
                done.push(format!("insert {s:?} in line {} at byte {at}", l % n + 1));
            }
            CsvEdit::SetCell(l, c, s) | CsvEdit::InsertCell(l, c, s) => {
                let mut cells: Vec<String> = lines[l % n].split(',').map(str::to_string).collect();
                let m = cells.len();
                if matches!(e, CsvEdit::SetCell(..)) {
                    cells[c % m] = s.clone();
                    done.push(format!(
                        "line {} cell {} = {}",
                        l % n + 1,
                        c % m + 1,
                        short_cell(s)
                    ));
                } else {
                    cells.insert(c % (m + 1), s.clone());
                    done.push(format!(
                        "line {}: insert cell {} = {}",
                        l % n + 1,
                        c % (m + 1) + 1,
                        short_cell(s)
                    ));
                }
                lines[l % n] = cells.join(",");
            }
            CsvEdit::DeleteCell(l, c) => {
                let mut cells: Vec<&str> = lines[l % n].split(',').collect();
                let m = cells.len();
                cells.remove(c % m);
                lines[l % n] = cells.join(",");
                done.push(format!("line {}: delete cell {}", l % n + 1, c % m + 1));
            }
        }
    }
    let mut out = lines.join("\n");
    out.push('\n');
    (out, done.join("; "))
}

fn short_cell(s: &str) -> String {
    if s.len() > 40 {
        format!("{:?}... ({} bytes)", &s[..boundary(s, 40)], s.len())
    } else {
        format!("{s:?}")
    }
}

#[test]
fn mutated_strain_files_parse_or_are_refused() {
    model();
    fuzz(
        "synthetic.csv",
        prop::collection::vec(csv_edit(), 1..=4),
        |edits, record| {
            let (text, desc) = edit_csv(STRAINS, &edits);
            let label = format!("synthetic.csv: {desc}");
            bounded(record, label, || check_parse(&text))
        },
    );
}

/// A cell of the real file that is not a number, in a numeric column of a data line: the
/// error names that line and that column.
#[test]
fn a_bad_cell_is_reported_on_its_line_and_column() {
    model();
    let lines: Vec<&str> = STRAINS.lines().collect();
    let header_at = lines
        .iter()
        .position(|l| l.starts_with("condition,"))
        .expect("a header");
    let header: Vec<&str> = lines[header_at].split(',').collect();
    let numeric: Vec<usize> = header
        .iter()
        .enumerate()
        .filter(|(_, h)| !["condition", "structure"].contains(h))
        .map(|(i, _)| i)
        .collect();
    let bad = prop::sample::select(vec![
        "abc", "NaN", "inf", "-inf", "1e309", "--1", "0x1", "2.9.1", "ñ", "\"1\"x",
    ]);
    let strategy = (
        header_at + 1..lines.len(),
        prop::sample::select(numeric),
        bad,
    );
    fuzz("bad cell", strategy, |(at, col, bad), record| {
        let mut edited: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
        let mut cells: Vec<&str> = lines[at].split(',').collect();
        cells[col] = bad;
        edited[at] = cells.join(",");
        let text = edited.join("\n");
        let label = format!(
            "synthetic.csv line {} column {} = {bad:?}",
            at + 1,
            header[col]
        );
        bounded(record, label, || {
            match StrainData::parse(&text, FILE, structures(), &MUSCLES) {
                Err(IdentifyError::Data { line, column, .. })
                    if line == at as u64 + 1 && column.as_deref() == Some(header[col]) =>
                {
                    Ok("refused where it is")
                }
                Err(e) => Err(format!("the error {e} names another place")),
                Ok(_) => Err("accepted".into()),
            }
        })
    });
}

// ---------------------------------------------------------------------------------------
// Experiment files.
// ---------------------------------------------------------------------------------------

/// Parses an experiment file and checks it against the full model: every rejection names
/// the file.
fn check_experiment(text: &str) -> Result<&'static str, String> {
    const NAME: &str = "identify.json";
    let names = |e: IdentifyError| {
        let m = e.to_string();
        if m.starts_with(&format!("{NAME}: ")) {
            Ok(())
        } else {
            Err(format!("the error {m:?} does not start with {NAME:?}"))
        }
    };
    let exp = match IdentifyExperiment::parse(text, NAME) {
        Ok(exp) => exp,
        Err(e) => return names(e).map(|_| "refused"),
    };
    if let Err(e) = exp.check_against(model(), NAME) {
        return names(e).map(|_| "refused against the model");
    }
    let mid: Vec<f64> = exp
        .free
        .iter()
        .map(|p| 0.5 * (p.bounds[0] + p.bounds[1]))
        .collect();
    let params = exp.to_params(model(), &mid);
    match exp.from_params(model(), &params) {
        Ok(x) if x.len() == exp.free.len() => Ok("accepted"),
        Ok(x) => Err(format!(
            "{} values for {} free parameters",
            x.len(),
            exp.free.len()
        )),
        // The midpoint of two accepted corners may still be refused (a pulley between
        // two acceptable radii always fits, but not every combination need).
        Err(_) => Ok("accepted; the midpoint is refused"),
    }
}

#[test]
fn the_real_experiment_file_is_accepted() {
    assert_eq!(check_experiment(EXPERIMENT), Ok("accepted"));
}

#[test]
fn mutated_experiment_files_parse_or_are_refused() {
    model();
    let base: Value = serde_json::from_str(EXPERIMENT).unwrap();
    fuzz("identify.json", mutations(), |ms, record| {
        let (doc, desc) = mutate(&base, &ms);
        let label = format!("identify.json: {desc}");
        bounded(record, label, || check_experiment(&doc.to_string()))
    });
}
