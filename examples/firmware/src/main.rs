//! monoslam's filter on a microcontroller: the two track sets of `data/` (60 frames, 20 and 50
//! features) stepped frame by frame on a Cortex-M7 under QEMU (`mps2-an500`), each final pose
//! printed over semihosting with the heap's high-water mark and the instructions per step.
//! docs/embedded.md says how to build and run it; tests/firmware.rs compares it with the host.
#![no_std]
#![no_main]

extern crate alloc;

mod run;

use core::alloc::{GlobalAlloc, Layout};
use core::sync::atomic::{AtomicU32, AtomicUsize, Ordering};
use cortex_m::peripheral::SYST;
use cortex_m::peripheral::syst::SystClkSource;
use cortex_m_rt::{entry, exception};
use cortex_m_semihosting::{debug, hprintln};
use embedded_alloc::LlffHeap;

/// The heap: the board's 16 MiB of PSRAM (at 0x6000_0000 on the AN500; the 4 MiB of SSRAM2/3
/// hold the stack and statics, memory.x).
const HEAP_START: usize = 0x6000_0000;
const HEAP_BYTES: usize = 16 << 20;

/// The allocator, counting the bytes in use and their high-water mark.
struct Counting {
    heap: LlffHeap,
    in_use: AtomicUsize,
    peak: AtomicUsize,
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { self.heap.alloc(layout) };
        if !p.is_null() {
            let now = self.in_use.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
            self.peak.fetch_max(now, Ordering::Relaxed);
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        self.in_use.fetch_sub(layout.size(), Ordering::Relaxed);
        unsafe { self.heap.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static HEAP: Counting = Counting { heap: LlffHeap::empty(), in_use: AtomicUsize::new(0), peak: AtomicUsize::new(0) };

/// SysTick's wraps (it counts down 2^24 processor clocks from its reload value).
static WRAPS: AtomicU32 = AtomicU32::new(0);
const SYST_RELOAD: u32 = 0x00ff_ffff;

#[exception]
fn SysTick() {
    WRAPS.fetch_add(1, Ordering::Relaxed);
}

/// Processor clocks since SysTick started. Under `qemu -icount shift=0` the virtual clock moves
/// one nanosecond per instruction, so this counts instructions (the board's clock is 25 MHz:
/// one tick per 40 instructions), the same on every host.
fn ticks() -> u64 {
    loop {
        let wraps = WRAPS.load(Ordering::Relaxed);
        let current = SYST::get_current();
        if WRAPS.load(Ordering::Relaxed) == wraps {
            return u64::from(wraps) * u64::from(SYST_RELOAD + 1) + u64::from(SYST_RELOAD - current);
        }
    }
}

unsafe extern "C" {
    static __stext: u8;
    static __etext: u8;
    static __srodata: u8;
    static __erodata: u8;
}

#[entry]
fn main() -> ! {
    // SAFETY: the PSRAM is RAM nothing else uses, and the heap is initialised once, here.
    unsafe { HEAP.heap.init(HEAP_START, HEAP_BYTES) };

    let mut core = cortex_m::Peripherals::take().expect("the peripherals, taken once");
    core.SYST.set_clock_source(SystClkSource::Core);
    core.SYST.set_reload(SYST_RELOAD);
    core.SYST.clear_current();
    core.SYST.enable_interrupt();
    core.SYST.enable_counter();

    // The linker script's symbols: only their addresses are read.
    let text = &raw const __etext as usize - &raw const __stext as usize;
    let rodata = &raw const __erodata as usize - &raw const __srodata as usize;
    hprintln!("size text {} rodata {}", text, rodata);

    // How many ticks a known number of instructions takes: a loop of two instructions.
    const LOOPS: u32 = 1_000_000;
    let before = ticks();
    // SAFETY: a register-only countdown loop.
    unsafe { core::arch::asm!("2:", "subs {0}, {0}, #1", "bne 2b", inout(reg) LOOPS => _, options(nomem, nostack)) };
    let calibration = ticks() - before;
    hprintln!("calibration instructions {} ticks {}", 2 * LOOPS, calibration);

    let mut failed = false;
    for set in &run::TRACK_SETS {
        let mut base = 0;
        let mut mark = || {
            base = HEAP.in_use.load(Ordering::Relaxed);
            HEAP.peak.store(base, Ordering::Relaxed);
        };
        match run::run(set, &mut ticks, &mut mark) {
            Ok(out) => {
                let peak = HEAP.peak.load(Ordering::Relaxed) - base;
                let costs = &out.step_costs;
                let mean = costs.iter().sum::<u64>() / costs.len() as u64;
                let max = costs.iter().max().copied().unwrap_or(0);
                hprintln!("{}", run::pose_line(set.name, &out.last));
                hprintln!(
                    "cost {} features {} frames {} heap_peak_bytes {} ticks_per_step_mean {} ticks_per_step_max {}",
                    set.name,
                    out.last.features_in_state,
                    costs.len(),
                    peak,
                    mean,
                    max
                );
            }
            Err(e) => {
                hprintln!("error {}", e);
                failed = true;
            }
        }
    }
    debug::exit(if failed { debug::EXIT_FAILURE } else { debug::EXIT_SUCCESS });
    loop {
        cortex_m::asm::wfi();
    }
}

#[panic_handler]
fn panic(info: &core::panic::PanicInfo) -> ! {
    hprintln!("panic {}", info);
    debug::exit(debug::EXIT_FAILURE);
    loop {
        cortex_m::asm::wfi();
    }
}
