//! Memory: valgrind memcheck over 1000 instantiate / initialize / step / serialize /
//! deserialize / free cycles through the packaged FMU's shared library (no leak, no
//! invalid access; under `CI=true` a missing valgrind fails the test, elsewhere the test
//! passes with a message saying the leak check did not run), and the heap
//! an instance holds, measured with a counting allocator around the same code linked into
//! this test (the library as an rlib).
//!
//! `BPSV_CYCLES` sets the number of cycles of the valgrind run (1000).

mod common;
#[macro_use]
mod harness;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::ffi::c_char;
use std::path::PathBuf;
use std::process::Command;
use std::ptr::{null, null_mut};

use brake_pressure_servo_valve::fmu::fmi2_exports as lib;
use brake_pressure_servo_valve::interface;
use harness::*;

// --- a counting allocator: live heap bytes of the calling thread ---------------------------

struct Counting;

thread_local! {
    static LIVE: Cell<isize> = const { Cell::new(0) };
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count(bytes: isize, allocations: usize) {
    let _ = LIVE.try_with(|c| c.set(c.get() + bytes));
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + allocations));
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = System.alloc(layout);
        if !p.is_null() {
            count(layout.size() as isize, 1);
        }
        p
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        let p = System.alloc_zeroed(layout);
        if !p.is_null() {
            count(layout.size() as isize, 1);
        }
        p
    }
    unsafe fn dealloc(&self, p: *mut u8, layout: Layout) {
        System.dealloc(p, layout);
        count(-(layout.size() as isize), 0);
    }
    unsafe fn realloc(&self, p: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let q = System.realloc(p, layout, new_size);
        if !q.is_null() {
            count(new_size as isize - layout.size() as isize, 1);
        }
        q
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// Held by every test that counts the heap: the FMU-state registry is one map for the whole
/// process, so a node that one test's thread allocated can be freed by another's; the
/// counting tests run one at a time.
static COUNTING: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn counting_alone() -> std::sync::MutexGuard<'static, ()> {
    COUNTING.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
}

fn live() -> isize {
    LIVE.with(|c| c.get())
}

fn allocations() -> usize {
    ALLOCATIONS.with(|c| c.get())
}

// --- the linked-in FMU -----------------------------------------------------------------------

fn callbacks() -> sys::fmi2CallbackFunctions {
    sys::fmi2CallbackFunctions {
        logger: quiet_logger(),
        allocateMemory: Some(calloc),
        freeMemory: Some(free),
        stepFinished: None,
        componentEnvironment: null_mut(),
    }
}

/// Heap held at each stage of an instance's life, in bytes.
#[derive(Debug)]
struct Footprint {
    instantiated: isize,
    initialized: isize,
    after_steps: isize,
    fmu_state: isize,
    serialized: usize,
    allocations_per_step: f64,
}

fn footprint(steps: usize) -> Footprint {
    let cb = callbacks();
    let guid = std::ffi::CString::new(interface::GUID).unwrap();
    let current = var("current").vr;
    let base = live();
    unsafe {
        let c =
            lib::fmi2Instantiate(c"memory".as_ptr(), sys::fmi2Type_fmi2CoSimulation, guid.as_ptr(), null(), &cb, 0, 0);
        assert!(!c.is_null());
        let instantiated = live() - base;
        assert_eq!(lib::fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(lib::fmi2EnterInitializationMode(c), OK);
        assert_eq!(lib::fmi2ExitInitializationMode(c), OK);
        let initialized = live() - base;
        assert_eq!(lib::fmi2SetReal(c, &current, 1, &0.04), OK);
        assert_eq!(lib::fmi2DoStep(c, 0.0, 1e-3, 1), OK);
        let (before, n0) = (live(), allocations());
        for k in 1..=steps {
            assert_eq!(lib::fmi2DoStep(c, k as f64 * 1e-3, 1e-3, 1), OK);
        }
        let per_step = (allocations() - n0) as f64 / steps as f64;
        assert_eq!(live(), before, "steps hold no more memory");
        let after_steps = live() - base;
        let mut state: sys::fmi2FMUstate = null_mut();
        let b = live();
        assert_eq!(lib::fmi2GetFMUstate(c, &mut state), OK);
        let fmu_state = live() - b;
        let mut serialized = 0;
        assert_eq!(lib::fmi2SerializedFMUstateSize(c, state, &mut serialized), OK);
        assert_eq!(lib::fmi2FreeFMUstate(c, &mut state), OK);
        assert_eq!(lib::fmi2Terminate(c), OK);
        lib::fmi2FreeInstance(c);
        assert_eq!(live(), base, "everything is freed with the instance");
        Footprint { instantiated, initialized, after_steps, fmu_state, serialized, allocations_per_step: per_step }
    }
}

#[test]
fn heap_per_instance() {
    let _alone = counting_alone();
    let f = footprint(100);
    println!(
        "heap per instance: {} bytes instantiated, {} bytes initialized, {} bytes after 100 steps \
         ({:.2} allocations per step); an FMU state {} bytes, serialized {} bytes",
        f.instantiated, f.initialized, f.after_steps, f.allocations_per_step, f.fmu_state, f.serialized
    );
    assert!(f.initialized > 0 && f.initialized < 1 << 20, "{f:?}");
    assert!(f.allocations_per_step < 1.0, "{f:?}");
}

/// A closed loop with logging off (set the current, step, read the outputs) allocates
/// nothing, and a tunable parameter changed between steps holds no more memory afterwards.
#[test]
fn closed_loop_allocates_nothing() {
    let _alone = counting_alone();
    let cb = callbacks();
    let guid = std::ffi::CString::new(interface::GUID).unwrap();
    let (current, kg) = (var("current").vr, var("actuator.Kg").vr);
    let outputs = output_vrs();
    let mut y = vec![0.0; outputs.len()];
    unsafe {
        let c =
            lib::fmi2Instantiate(c"memory".as_ptr(), sys::fmi2Type_fmi2CoSimulation, guid.as_ptr(), null(), &cb, 0, 0);
        assert_eq!(lib::fmi2SetupExperiment(c, 1, 1e-6, 0.0, 0, 0.0), OK);
        assert_eq!(lib::fmi2EnterInitializationMode(c), OK);
        assert_eq!(lib::fmi2ExitInitializationMode(c), OK);
        assert_eq!(lib::fmi2DoStep(c, 0.0, 1e-3, 1), OK);
        let (before, n0) = (live(), allocations());
        for k in 1..=200 {
            assert_eq!(lib::fmi2SetReal(c, &current, 1, &(0.04 * k as f64 / 200.0)), OK);
            assert_eq!(lib::fmi2DoStep(c, k as f64 * 1e-3, 1e-3, 1), OK);
            assert_eq!(lib::fmi2GetReal(c, outputs.as_ptr(), outputs.len(), y.as_mut_ptr()), OK);
        }
        assert_eq!((live(), allocations()), (before, n0), "no allocation in 200 closed-loop steps");
        assert_eq!(lib::fmi2SetReal(c, &kg, 1, &2e6), OK);
        assert_eq!(lib::fmi2DoStep(c, 0.201, 1e-3, 1), OK);
        assert_eq!(live(), before, "a tuned parameter holds no more memory");
        lib::fmi2FreeInstance(c);
    }
}

#[test]
fn many_cycles_return_every_byte() {
    let _alone = counting_alone();
    let cb = callbacks();
    let guid = std::ffi::CString::new(interface::GUID).unwrap();
    let _ = footprint(1);
    let base = live();
    for _ in 0..200 {
        unsafe {
            let c = lib::fmi2Instantiate(
                c"memory".as_ptr(),
                sys::fmi2Type_fmi2CoSimulation,
                guid.as_ptr(),
                null(),
                &cb,
                0,
                1,
            );
            assert_eq!(lib::fmi2EnterInitializationMode(c), OK);
            // Refused calls allocate their messages: they must free them too.
            assert_eq!(lib::fmi2DoStep(c, 0.0, 1e-3, 1), ERROR);
            assert_eq!(lib::fmi2ExitInitializationMode(c), OK);
            assert_eq!(lib::fmi2DoStep(c, 0.0, 1e-4, 1), OK);
            let mut state: sys::fmi2FMUstate = null_mut();
            assert_eq!(lib::fmi2GetFMUstate(c, &mut state), OK);
            let mut size = 0;
            assert_eq!(lib::fmi2SerializedFMUstateSize(c, state, &mut size), OK);
            let mut bytes = vec![0u8; size];
            assert_eq!(lib::fmi2SerializeFMUstate(c, state, bytes.as_mut_ptr() as *mut c_char, size), OK);
            bytes[size / 2] ^= 1;
            assert_eq!(lib::fmi2DeSerializeFMUstate(c, bytes.as_ptr() as *const c_char, size, &mut state), ERROR);
            assert_eq!(lib::fmi2FreeFMUstate(c, &mut state), OK);
            lib::fmi2FreeInstance(c);
        }
    }
    assert_eq!(live(), base, "200 cycles leave nothing behind");
}

// --- valgrind over the shared library ---------------------------------------------------------

fn valgrind() -> Option<PathBuf> {
    std::env::var_os("PATH")?.to_str()?.split(':').map(|d| PathBuf::from(d).join("valgrind")).find(|p| p.is_file())
}

/// One cycle through the packaged FMU's shared library.
fn cycle(k: usize) {
    let inst = Inst::new();
    assert_eq!(inst.set("current", 0.001 * (k % 50) as f64), OK);
    inst.init();
    for i in 0..3 {
        assert_eq!(inst.step(i as f64 * 1e-5, 1e-5), OK);
    }
    assert_eq!(inst.step(1.0, 1e-5), ERROR, "a refused call (message allocated and freed)");
    let s = inst.get_state();
    let bytes = inst.serialize(s);
    let (status, s2) = inst.deserialize(&bytes);
    assert_eq!(status, OK);
    assert_eq!(call!(fmi2SetFMUstate(inst.c, s2)), OK);
    let (status, none) = inst.deserialize(&bytes[..bytes.len() - 1]);
    assert!(status == ERROR && none.is_null());
    inst.free_state(s);
    inst.free_state(s2);
    inst.output_bits();
    assert_eq!(call!(fmi2Terminate(inst.c)), OK);
}

/// The cycles valgrind watches (in a child process); a few on their own otherwise.
#[test]
fn cycles_through_the_shared_library() {
    let child = std::env::var_os("BPSV_MEMORY_CHILD").is_some();
    let n = if child { std::env::var("BPSV_CYCLES").ok().and_then(|v| v.parse().ok()).unwrap_or(1000) } else { 20 };
    for k in 0..n {
        cycle(k);
    }
    if child {
        println!("{n} cycles done");
    }
}

#[test]
fn valgrind_finds_no_leak_and_no_invalid_access() {
    if std::env::var_os("BPSV_MEMORY_CHILD").is_some() {
        return;
    }
    let Some(valgrind) = valgrind() else {
        // On CI a missing tool is a failure, not a skip (.ci/run installs valgrind).
        assert!(
            std::env::var("CI").as_deref() != Ok("true"),
            "valgrind is not installed and CI=true: the leak check cannot run (apt-get install -y valgrind)"
        );
        // Written to stderr itself, not through eprintln!, which the test harness captures:
        // the notice shows in a passing run.
        use std::io::Write;
        let _ = writeln!(
            std::io::stderr(),
            "NOT RUN: valgrind is not installed (apt-get install valgrind); the leak check did not run"
        );
        return;
    };
    let cycles = std::env::var("BPSV_CYCLES").unwrap_or_else(|_| "1000".into());
    common::unpacked(); // unpack the FMU before the child runs
                        // The test harness's own handle of its main thread is reported "possibly lost" (it is
                        // freed by no one at exit); it is not the FMU's, and suppressed by its stack alone.
    let suppressions = std::env::temp_dir().join(format!("bpsv-memcheck-{}.supp", std::process::id()));
    std::fs::write(
        &suppressions,
        "{\n   libtest_main_thread_handle\n   Memcheck:Leak\n   match-leak-kinds: possible\n   ...\n   fun:*init_current*\n   ...\n   fun:*test_main*\n}\n",
    )
    .unwrap();
    let exe = std::env::current_exe().unwrap();
    let out = Command::new(&valgrind)
        .args([
            "--leak-check=full",
            "--show-leak-kinds=definite,indirect,possible",
            "--error-exitcode=1",
            "--num-callers=40",
        ])
        .arg(format!("--suppressions={}", suppressions.display()))
        .arg(&exe)
        .args(["--exact", "cycles_through_the_shared_library", "--test-threads=1", "--nocapture"])
        .env("BPSV_MEMORY_CHILD", "1")
        .env("BPSV_CYCLES", &cycles)
        .output()
        .expect("run valgrind");
    let _ = std::fs::remove_file(&suppressions);
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    let line = |key: &str| {
        stderr
            .lines()
            .find(|l| l.contains(key))
            .map(|l| l.split("== ").last().unwrap_or(l).trim().to_string())
            .unwrap_or_default()
    };
    assert!(
        out.status.success() && stdout.contains(&format!("{cycles} cycles done")),
        "valgrind memcheck failed ({}):\n{stderr}\n{stdout}",
        out.status
    );
    for key in
        ["definitely lost: 0 bytes", "indirectly lost: 0 bytes", "possibly lost: 0 bytes", "ERROR SUMMARY: 0 errors"]
    {
        assert!(
            stderr.contains(key) || (key.contains("lost") && stderr.contains("All heap blocks were freed")),
            "no \"{key}\":\n{stderr}"
        );
    }
    println!("valgrind: {}; {}; {}", line("total heap usage"), line("definitely lost"), line("ERROR SUMMARY"));
    println!("valgrind memcheck: {cycles} cycles through the shared library, no leak, no invalid access");
}
