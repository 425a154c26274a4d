//! In-place streaming of the D3Q19 lattice (the AA pattern, `flowtank_fsi::lbm3d::in_place`)
//! against the two-lattice pull kernel, the independent implementation of the same step: the
//! same fields bit for bit after every step (odd steps in the swapped layout, even ones in the
//! natural layout, where the stored populations must agree too), under every combination of
//! walls, every operator, a body force, both precisions and any thread count; and half the
//! memory.
#![allow(clippy::unwrap_used)] // tests may panic on what they check

use flowtank_fsi::lbm::Real;
use flowtank_fsi::lbm3d::reference::wavy_state;
use flowtank_fsi::lbm3d::{
    AxisBoundary, DEFAULT_MEMORY_LIMIT_BYTES, Lbm3, Lbm3Error, Operator3, Streaming, Wall, Walls3,
    lattice_bytes,
};

fn lattice<T: Real>(
    dims: [usize; 3],
    op: Operator3,
    walls: Walls3,
    force: [f64; 3],
    streaming: Streaming,
) -> Lbm3<T> {
    let mut lbm = Lbm3::<T>::with_streaming(
        dims,
        op,
        walls,
        force,
        streaming,
        DEFAULT_MEMORY_LIMIT_BYTES,
    )
    .unwrap();
    lbm.init_equilibrium(wavy_state(dims));
    lbm
}

fn bits<T: Real>(lbm: &Lbm3<T>) -> Vec<u64> {
    lbm.populations()
        .planes()
        .iter()
        .flat_map(|p| p.iter().map(|v| v.to_f64().to_bits()))
        .collect()
}

/// Steps both lattices `steps` times, comparing the fields after every step and the stored
/// populations whenever the in-place one is in the natural layout.
fn assert_same_run<T: Real>(a: &mut Lbm3<T>, b: &mut Lbm3<T>, steps: u64, what: &str) {
    for n in 1..=steps {
        a.step();
        b.step();
        assert!(
            a.macroscopic() == b.macroscopic(),
            "{what}: fields differ after step {n}"
        );
        assert_eq!(b.natural_layout(), n % 2 == 0, "{what}: layout after {n}");
        if n % 2 == 0 {
            assert!(bits(a) == bits(b), "{what}: populations differ after {n}");
        }
    }
    assert!(b.is_finite(), "{what}");
}

const KINDS: [AxisBoundary; 4] = [
    AxisBoundary::Periodic,
    AxisBoundary::NO_SLIP,
    AxisBoundary::FREE_SLIP,
    AxisBoundary::Walls {
        low: Wall::NoSlip,
        high: Wall::FreeSlip,
    },
];

#[test]
fn in_place_streaming_reproduces_the_two_lattice_step_bit_for_bit_under_every_wall_combination() {
    // 7 x 5 x 8: odd and even sizes, interior rows through the vector loop and rows next to
    // walls through the gathered rim, layers of all three residues of the natural step
    let ops = [
        Operator3::Bgk { tau: 0.6 },
        Operator3::trt(0.8),
        Operator3::RegularizedBgk { tau: 0.55 },
        Operator3::RegularizedSmagorinskyBgk {
            tau: 0.51,
            smagorinsky_constant: 0.15,
        },
    ];
    let force = [1e-5, -2e-5, 3e-6];
    let mut cases = 0;
    for x in KINDS {
        for y in KINDS {
            for z in KINDS {
                let walls = Walls3 { x, y, z };
                for op in ops {
                    let dims = [7, 5, 8];
                    let mut a = lattice::<f64>(dims, op, walls, force, Streaming::TwoLattices);
                    let mut b = lattice::<f64>(dims, op, walls, force, Streaming::InPlace);
                    assert_same_run(&mut a, &mut b, 6, &format!("{} {walls:?}", op.name()));
                    cases += 1;
                }
            }
        }
    }
    assert_eq!(cases, 256);
}

#[test]
fn in_place_streaming_matches_in_f32_on_a_periodic_box_and_a_channel() {
    let channel = Walls3 {
        x: AxisBoundary::Periodic,
        y: AxisBoundary::FREE_SLIP,
        z: AxisBoundary::NO_SLIP,
    };
    for walls in [Walls3::PERIODIC, channel] {
        let op = Operator3::trt(0.6);
        let dims = [33, 18, 13];
        let force = [2e-6, 0.0, 0.0];
        let mut a = lattice::<f32>(dims, op, walls, force, Streaming::TwoLattices);
        let mut b = lattice::<f32>(dims, op, walls, force, Streaming::InPlace);
        assert_same_run(&mut a, &mut b, 9, &format!("f32 {walls:?}"));
    }
}

#[test]
fn in_place_results_do_not_depend_on_the_thread_count() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let walls = Walls3 {
                x: AxisBoundary::NO_SLIP,
                y: AxisBoundary::Walls {
                    low: Wall::NoSlip,
                    high: Wall::FreeSlip,
                },
                z: AxisBoundary::Periodic,
            };
            let op = Operator3::RegularizedBgk { tau: 0.7 };
            let mut lbm = lattice::<f64>(
                [17, 9, 12],
                op,
                walls,
                [1e-5, 0.0, 2e-5],
                Streaming::InPlace,
            );
            lbm.run(31);
            (bits(&lbm), lbm.total_mass().to_bits(), lbm.macroscopic())
        })
    };
    let (p1, m1, f1) = run(1);
    let (p2, m2, f2) = run(3);
    assert!(p1 == p2, "populations differ");
    assert_eq!(m1, m2);
    assert_eq!(f1, f2);
}

#[test]
fn in_place_streaming_holds_one_lattice_and_fits_where_two_do_not() {
    let op = Operator3::Bgk { tau: 0.8 };
    let dims = [16, 16, 16];
    let per_cell = |streaming| {
        lattice::<f32>(dims, op, Walls3::PERIODIC, [0.0; 3], streaming).bytes_per_cell()
    };
    let (two, one) = (
        per_cell(Streaming::TwoLattices),
        per_cell(Streaming::InPlace),
    );
    // 19 f32 per cell per lattice, plus the pads' share (19 x 48 elements over 4096 cells)
    let pads = 19.0 * 48.0 * 4.0 / 4096.0;
    assert!((one - (76.0 + pads)).abs() < 1e-9, "in place {one} B/cell");
    assert!((two - 2.0 * one).abs() < 1e-9, "two lattices {two} B/cell");
    // a limit of one lattice's bytes admits the in-place lattice and refuses two, by name
    let limit =
        u64::try_from(lattice_bytes::<f32>(16, 16, 16, Streaming::InPlace).unwrap()).unwrap();
    let walls = Walls3::PERIODIC;
    let two = Lbm3::<f32>::with_streaming(dims, op, walls, [0.0; 3], Streaming::TwoLattices, limit);
    let e = two.unwrap_err();
    assert!(matches!(e, Lbm3Error::TooLarge { lattices: 2, .. }), "{e}");
    assert!(e.to_string().contains("stream in place"), "{e}");
    assert!(
        Lbm3::<f32>::with_streaming(dims, op, walls, [0.0; 3], Streaming::InPlace, limit).is_ok()
    );
    // the tank at 2 mm cells, 600 x 300 x 150 in f32: one lattice 1.9 GiB, two 3.8 GiB
    let tank = |s| lattice_bytes::<f32>(600, 300, 150, s).unwrap() as f64 / (1u64 << 30) as f64;
    let (t1, t2) = (tank(Streaming::InPlace), tank(Streaming::TwoLattices));
    assert!(
        (t1 - 1.91).abs() < 0.01 && (t2 - 2.0 * t1).abs() < 1e-9,
        "{t1} {t2} GiB"
    );
}
