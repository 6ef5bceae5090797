//! What the loaders' property tests share (`crates/model/tests/fuzz_inputs.rs` and
//! `crates/identify/tests/fuzz_strains.rs`, each of which includes this file as a module):
//! a counting global allocator and a watchdog that hold every case to a time and memory
//! budget, a runner that measures each case and reports the slowest and the largest, and
//! random mutations of JSON documents (numbers, strings, nulls, deleted keys, duplicated
//! entries, swapped values), each told in words so that a failure says what input broke.
//! The settings (`EXTENSOR_FUZZ_CASES`, `EXTENSOR_FUZZ_SEED`, `EXTENSOR_FUZZ_BUDGET_MS`,
//! `EXTENSOR_FUZZ_MEMORY_MB`) are described in those files.

// Each test binary uses a part of it.
#![allow(dead_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::{Cell, RefCell};
use std::collections::BTreeMap;
use std::io::Write;
use std::panic::AssertUnwindSafe;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Mutex, OnceLock};
use std::time::{Duration, Instant};

use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestCaseError, TestError, TestRunner};
use serde_json::Value;

// ---------------------------------------------------------------------------------------
// Budgets: a counting allocator, a watchdog, and a runner that measures each case.
// ---------------------------------------------------------------------------------------

/// Counts the bytes each thread holds, and refuses an allocation that would take an armed
/// thread (one running a case) past its hard cap, after printing the case on stderr.
pub(crate) struct Counting;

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

pub(crate) fn reserve(bytes: usize) -> bool {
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

pub(crate) fn release(bytes: usize) {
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

pub(crate) fn env_u64(name: &str, default: u64) -> u64 {
    match std::env::var(name) {
        Ok(v) => v
            .trim()
            .parse()
            .unwrap_or_else(|_| panic!("{name}={v:?} is not a whole number")),
        Err(_) => default,
    }
}

/// Cases per property.
pub(crate) fn cases() -> u32 {
    env_u64("EXTENSOR_FUZZ_CASES", 256) as u32
}

/// Wall-clock budget of one case.
pub(crate) fn time_budget() -> Duration {
    Duration::from_millis(env_u64("EXTENSOR_FUZZ_BUDGET_MS", 2000))
}

/// Memory budget of one case (bytes allocated above what the thread held at its start).
pub(crate) fn memory_budget() -> usize {
    (env_u64("EXTENSOR_FUZZ_MEMORY_MB", 256) as usize) << 20
}

pub(crate) fn hard_memory_cap() -> usize {
    4 * memory_budget()
}

/// The seed of a property: fixed (from its name) unless `EXTENSOR_FUZZ_SEED` is a number
/// (that seed) or `random` (a fresh one, printed with the results so that it can be rerun).
pub(crate) fn seed(property: &str) -> u64 {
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

pub(crate) type Running = BTreeMap<u64, (Instant, String)>;

pub(crate) fn running() -> &'static Mutex<Running> {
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

pub(crate) fn install_panic_hook() {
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
pub(crate) struct Record {
    /// Cases run, counting shrink steps.
    pub(crate) cases: u64,
    /// How the cases ended, by outcome.
    pub(crate) outcomes: BTreeMap<&'static str, u64>,
    pub(crate) slowest: (Duration, String),
    pub(crate) largest: (usize, String),
}

/// Runs one case within the budgets: a panic, a case slower than the time budget or one that
/// allocates more than the memory budget fails (and proptest shrinks it). `label` says in
/// words what the case is; the case returns how it ended (e.g. "refused", "solved"), or
/// why it breaks a property.
pub(crate) fn bounded(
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
pub(crate) fn fuzz<S: Strategy>(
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
pub(crate) enum Replacement {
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
pub(crate) enum NumberTweak {
    /// x -> x (1 + r) (rounded, for an integer).
    Relative(f64),
    /// x -> this (an integer if it is one).
    Set(f64),
    /// x -> this integer.
    Integer(i64),
}

/// A change of a string that keeps it a string.
#[derive(Debug, Clone)]
pub(crate) enum StringTweak {
    /// Another string of the document (its n-th, cyclically): a name of another node,
    /// string, muscle, bone or obstacle.
    Other(usize),
    Text(String),
}

/// One edit of a JSON document. A `Vec<usize>` is a random walk from the root: at each
/// level the n-th child (cyclically), down to a leaf or to `depth` levels.
#[derive(Debug, Clone)]
pub(crate) enum Mutation {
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
pub(crate) const NASTY_NUMBERS: [f64; 26] = [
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

pub(crate) fn number() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => prop::sample::select(NASTY_NUMBERS.to_vec()),
        2 => -200.0f64..200.0,
        1 => -1.0f64..1.0,
        1 => prop::num::f64::NORMAL | prop::num::f64::ZERO | prop::num::f64::SUBNORMAL,
    ]
}

pub(crate) fn text() -> impl Strategy<Value = String> {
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

pub(crate) fn replacement() -> impl Strategy<Value = Replacement> {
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

pub(crate) fn walk() -> impl Strategy<Value = Vec<usize>> {
    prop::collection::vec(any::<usize>(), 8)
}

/// Depth of a walk: mostly down to a leaf, sometimes stopping at an object or array.
pub(crate) fn depth() -> impl Strategy<Value = usize> {
    prop_oneof![3 => Just(usize::MAX), 1 => 1usize..5]
}

pub(crate) fn number_tweak() -> impl Strategy<Value = NumberTweak> {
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

pub(crate) fn string_tweak() -> impl Strategy<Value = StringTweak> {
    prop_oneof![
        3 => any::<usize>().prop_map(StringTweak::Other),
        1 => text().prop_map(StringTweak::Text),
    ]
}

pub(crate) fn mutation() -> impl Strategy<Value = Mutation> {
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

pub(crate) fn mutations() -> impl Strategy<Value = Vec<Mutation>> {
    prop::collection::vec(mutation(), 1..=3)
}

/// A JSON pointer segment for `key`.
pub(crate) fn escape(key: &str) -> String {
    key.replace('~', "~0").replace('/', "~1")
}

/// The JSON pointers along a walk (the root's is "").
pub(crate) fn pointers(doc: &Value, walk: &[usize], depth: usize) -> Vec<String> {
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

pub(crate) fn strings_of(v: &Value, out: &mut Vec<String>) {
    match v {
        Value::String(s) => out.push(s.clone()),
        Value::Array(a) => a.iter().for_each(|x| strings_of(x, out)),
        Value::Object(m) => m.values().for_each(|x| strings_of(x, out)),
        _ => {}
    }
}

pub(crate) fn value_of(doc: &Value, with: &Replacement) -> Value {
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
pub(crate) fn boundary(s: &str, i: usize) -> usize {
    let mut i = i.min(s.len());
    while !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// A short form of a value for the descriptions.
pub(crate) fn short(v: &Value) -> String {
    let s = v.to_string();
    if s.len() > 60 {
        format!("{}... ({} chars)", &s[..boundary(&s, 60)], s.len())
    } else {
        s
    }
}

/// Splits a pointer into its parent's pointer and its last segment.
pub(crate) fn split(pointer: &str) -> Option<(&str, &str)> {
    pointer
        .rfind('/')
        .map(|i| (&pointer[..i], &pointer[i + 1..]))
}

/// Applies `m` to `doc`; returns what it did, in words (None if it did nothing).
pub(crate) fn apply(doc: &mut Value, m: &Mutation) -> Option<String> {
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
pub(crate) fn mutate(doc: &Value, ms: &[Mutation]) -> (Value, String) {
    let mut doc = doc.clone();
    let done: Vec<String> = ms.iter().filter_map(|m| apply(&mut doc, m)).collect();
    let desc = if done.is_empty() {
        "(unchanged)".to_string()
    } else {
        done.join("; ")
    };
    (doc, desc)
}
