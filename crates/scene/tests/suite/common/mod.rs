//! Shared test helpers: a bonded linear spring law with an exact energy, and assemblies.
#![allow(dead_code)]

use mesodem_contact::{
    ContactKinematics, ContactLaw, ContactResponse, ContactStiffness, ElasticProps, FlatJoint,
    FlatJointParams, FlatJointedMaterial, InstallBond, LinearLaw, PhaseTable,
};
use mesodem_contact::{LinearParams, LinearStiffness};
use mesodem_core::{Particles, Phase, Vec2, WallId};
use mesodem_integrator::{EnergyLedger, IntegratorParams};
use mesodem_scene::{BodyForce, Loading, Scene, SceneBuilder, WallSet, Walls};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Linear normal spring K_n (tension and compression while bonded, compression only once
/// broken) and an incremental shear spring K_s; the bond breaks when the tensile normal force
/// exceeds `strength`. Stored energy ½F_n²/K_n + ½F_s²/K_s.
#[derive(Debug, Clone, Copy)]
pub struct BondSpring {
    pub kn: f64,
    pub ks: f64,
    pub strength: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SpringState {
    pub bonded: bool,
    pub shear: f64,
}

impl ContactLaw for BondSpring {
    type State = SpringState;
    fn new_state(&self, _: &ContactKinematics) -> SpringState {
        SpringState {
            bonded: false,
            shear: 0.0,
        }
    }
    fn respond(&self, kin: &ContactKinematics, st: &mut SpringState) -> ContactResponse {
        let mut normal = self.kn * kin.gap; // tension positive
        let mut events = mesodem_contact::BreakEvents::default();
        let mut breakage = 0.0;
        if st.bonded && normal > self.strength {
            st.bonded = false;
            events.tension = 1;
            breakage = 0.5 * normal * normal / self.kn + 0.5 * st.shear * st.shear / self.ks;
            st.shear = 0.0;
        }
        if !st.bonded {
            normal = normal.min(0.0);
        }
        if st.bonded || normal < 0.0 {
            st.shear -= self.ks * kin.rel_velocity.dot(kin.tangent()) * kin.dt;
        } else {
            st.shear = 0.0;
        }
        ContactResponse {
            force: -normal * kin.normal + st.shear * kin.tangent(),
            moment: 0.0,
            normal_force: normal,
            shear_force: st.shear,
            stored_energy: 0.5 * normal * normal / self.kn + 0.5 * st.shear * st.shear / self.ks,
            dissipated_breakage: breakage,
            events,
            ..ContactResponse::default()
        }
    }
    fn stiffness(&self, _: &ContactKinematics, _: &SpringState) -> ContactStiffness {
        ContactStiffness {
            normal: self.kn,
            shear: self.ks,
            rotational: 0.0,
        }
    }
    fn persists(&self, st: &SpringState) -> bool {
        st.bonded
    }
}

impl InstallBond for BondSpring {
    fn install(&self, _: &ContactKinematics) -> SpringState {
        SpringState {
            bonded: true,
            shear: 0.0,
        }
    }
}

/// A triangular (hexagonal) lattice of `nx × ny` touching disks of radius `r`, density `rho`.
pub fn hex_lattice(nx: usize, ny: usize, r: f64, rho: f64) -> Particles {
    let mut p = Particles::new(1.0);
    let dy = r * 3f64.sqrt();
    for j in 0..ny {
        for i in 0..nx {
            let x = 2.0 * r * i as f64 + if j % 2 == 1 { r } else { 0.0 };
            let phase = if (i * 7 + j * 3) % 5 == 0 {
                Phase::Aggregate
            } else {
                Phase::Paste
            };
            p.push_disk(Vec2::new(x, dy * j as f64), r, rho, phase)
                .unwrap();
        }
    }
    p
}

/// Seeded random velocities and spins of magnitude up to `v` (m/s) and `v / r` (rad/s).
/// The hexagonal lattice of [`hex_lattice`] (radius `r`, density 2500) with every radius
/// shrunk by up to 4 % (seeded), so the disks are polydisperse and the joints are installed
/// across small gaps.
pub fn jittered(nx: usize, ny: usize, r: f64, seed: u64) -> Particles {
    let lattice = hex_lattice(nx, ny, r, 2500.0);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut p = Particles::new(lattice.thickness);
    for i in 0..lattice.len() {
        let ri = r * rng.gen_range(0.96..1.0);
        p.push_disk(lattice.position[i], ri, 2500.0, lattice.phase[i])
            .unwrap();
    }
    p
}

pub fn shake(p: &mut Particles, v: f64, seed: u64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for i in 0..p.len() {
        p.velocity[i] = Vec2::new(rng.gen_range(-v..v), rng.gen_range(-v..v));
        p.spin[i] = rng.gen_range(-v..v) / p.radius[i];
    }
}

/// Bitwise equality of two particle stores' kinematic state.
pub fn assert_bitwise_equal(a: &Particles, b: &Particles) {
    assert_eq!(a.len(), b.len());
    for i in 0..a.len() {
        let ok = a.position[i].x.to_bits() == b.position[i].x.to_bits()
            && a.position[i].y.to_bits() == b.position[i].y.to_bits()
            && a.velocity[i].x.to_bits() == b.velocity[i].x.to_bits()
            && a.velocity[i].y.to_bits() == b.velocity[i].y.to_bits()
            && a.spin[i].to_bits() == b.spin[i].to_bits()
            && a.rotation[i].to_bits() == b.rotation[i].to_bits()
            && a.force[i].x.to_bits() == b.force[i].x.to_bits()
            && a.force[i].y.to_bits() == b.force[i].y.to_bits()
            && a.torque[i].to_bits() == b.torque[i].to_bits();
        assert!(ok, "particle {i} differs");
    }
}

/// The energy ledger balances: relative balance error below `tol`.
pub fn assert_balanced(ledger: &EnergyLedger, tol: f64) {
    let e = ledger.relative_balance_error();
    assert!(e < tol, "{e:e}");
}

/// Two runs agree bit for bit: particles ([`assert_bitwise_equal`]), energy-balance error and
/// cracks.
pub fn assert_same_run<L, W, G, D>(a: &Scene<L, W, G, D>, b: &Scene<L, W, G, D>)
where
    L: ContactLaw,
    W: Walls,
    G: BodyForce,
    D: Loading,
{
    assert_bitwise_equal(a.particles(), b.particles());
    assert_eq!(
        a.ledger().balance_error().to_bits(),
        b.ledger().balance_error().to_bits()
    );
    assert_eq!(a.cracks(), b.cracks());
}

/// The stepping of the determinism tests: skin 0.05·`r`, `threads` workers, local damping 0.1.
pub fn determinism_stepping<L, W, G, D>(
    b: SceneBuilder<L, W, G, D>,
    r: f64,
    threads: usize,
) -> SceneBuilder<L, W, G, D>
where
    L: ContactLaw,
    W: Walls,
    G: BodyForce,
    D: Loading,
{
    b.skin(0.05 * r)
        .threads(threads)
        .integrator(IntegratorParams::new().with_damping(0.1).unwrap())
}

/// A two-phase flat-jointed material (paste E* 29 GPa, aggregate 60 GPa; σt 5 MPa, c 20 MPa,
/// φ 0.5 rad, μ 0.3; linear law with μ 0.5).
pub fn material() -> FlatJointedMaterial {
    let table = PhaseTable {
        paste: ElasticProps::new(29e9, 2.3).unwrap(),
        aggregate: ElasticProps::new(60e9, 2.0).unwrap(),
    };
    let joint = FlatJoint::new(FlatJointParams::new(table, 5e6, 20e6, 0.5, 0.3).unwrap()).unwrap();
    let linear = LinearLaw::deformability(table, 0.5).unwrap();
    FlatJointedMaterial { joint, linear }
}

/// Frictionless linear platens of normal stiffness 3·10¹⁰ N/m.
pub fn platen_law() -> LinearLaw {
    LinearLaw::new(
        LinearParams::new(
            LinearStiffness::Constant {
                normal: 3e10,
                shear: 1e10,
            },
            0.0,
            0.0,
        )
        .unwrap(),
    )
    .unwrap()
}

/// A bonded, shaken 30 × 24 prism (720 disks of radius 0.96–1 `r`) between two platens
/// closing at 1 m/s each.
pub fn platen_prism(r: f64) -> Scene<FlatJointedMaterial, WallSet<LinearLaw>> {
    let mut p = jittered(30, 24, r, 11);
    shake(&mut p, 0.2, 5);
    let (lo, hi) = p
        .position
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(x.y), b.max(x.y)));
    let mut walls = WallSet::new(platen_law());
    let bottom = walls
        .add_segment(Vec2::new(-5.0 * r, lo - r), Vec2::new(70.0 * r, lo - r))
        .unwrap();
    let top = walls
        .add_segment(Vec2::new(-5.0 * r, hi + r), Vec2::new(70.0 * r, hi + r))
        .unwrap();
    walls.set_velocity(bottom, Vec2::new(0.0, 1.0)).unwrap();
    walls.set_velocity(top, Vec2::new(0.0, -1.0)).unwrap();
    let mut s = Scene::builder(p, material())
        .walls(walls)
        .skin(0.05 * r)
        .integrator(IntegratorParams::new().with_damping(0.1).unwrap())
        .time_step(1e-7)
        .build()
        .unwrap();
    assert!(s.install_bonds_within(0.1 * r).unwrap() > 1500);
    let dt = s.stable_time_step(&Default::default()).unwrap();
    s.set_time_step(dt).unwrap();
    s
}

/// What a decomposed run leaves on rank 0 that a bitwise comparison of two runs checks (the
/// per-step figures are checked equal on every rank by the runner).
#[derive(Debug)]
pub struct RunFigures {
    /// The particles, gathered.
    pub particles: Particles,
    /// Per step: both platens' reaction force x, y and moment, as bits.
    pub platens: Vec<[u64; 6]>,
    /// The breaks, gathered.
    pub cracks: Vec<mesodem_scene::decomposition::DecomposedCrack>,
    /// The energy ledger.
    pub ledger: EnergyLedger,
    /// Neighbour rebuilds.
    pub rebuilds: u64,
}

impl RunFigures {
    /// The figures of `d` after its run (collective: every rank gathers), with the platen
    /// reactions `platens` recorded at each step.
    pub fn gathered<L, W, G, C, D>(
        d: &mut mesodem_scene::DecomposedScene<L, W, G, C, D>,
        platens: Vec<[u64; 6]>,
    ) -> Self
    where
        L: mesodem_scene::decomposition::RankLaw,
        W: mesodem_scene::decomposition::RankWalls,
        G: BodyForce + Clone,
        C: mesodem_scene::RankComm,
        D: Loading + Clone,
    {
        Self {
            particles: d.gather_particles().unwrap(),
            platens,
            cracks: d.gather_cracks().unwrap(),
            ledger: *d.ledger(),
            rebuilds: d.rebuilds(),
        }
    }

    /// Asserts that `other` is this run bit for bit: particles, platen reactions at every
    /// step, breaks, ledger and rebuilds.
    pub fn assert_same(&self, other: &RunFigures) {
        assert_bitwise_equal(&self.particles, &other.particles);
        assert_eq!(self.platens, other.platens);
        assert_eq!(self.cracks.len(), other.cracks.len());
        for (x, y) in self.cracks.iter().zip(&other.cracks) {
            assert_eq!(x.crack, y.crack);
        }
        assert_eq!(self.ledger, other.ledger);
        assert_eq!(self.rebuilds, other.rebuilds);
    }
}

/// Rank 0's figures of a run, after checking that every rank holds the same platen reactions
/// and ledger, with what each rank saw besides (`extra`, in rank order).
pub fn rank_zero<X>(per_rank: Vec<(RunFigures, X)>) -> (RunFigures, Vec<X>) {
    for r in &per_rank[1..] {
        let first = &per_rank[0].0;
        assert_eq!(
            r.0.platens, first.platens,
            "every rank holds the same reactions"
        );
        assert_eq!(r.0.ledger, first.ledger, "every rank holds the same ledger");
    }
    let (mut runs, extra): (Vec<RunFigures>, Vec<X>) = per_rank.into_iter().unzip();
    (runs.swap_remove(0), extra)
}

/// The platens' reactions of a wall part as bits: force x, y and moment of walls 0 and 1
/// (none for `()`).
pub trait PlatenReactions {
    /// The six reactions' bits.
    fn reactions(&self) -> [u64; 6];
}

impl PlatenReactions for WallSet<LinearLaw> {
    fn reactions(&self) -> [u64; 6] {
        let (a, ma) = self.reaction(WallId(0)).unwrap();
        let (b, mb) = self.reaction(WallId(1)).unwrap();
        [a.x, a.y, ma, b.x, b.y, mb].map(f64::to_bits)
    }
}

impl PlatenReactions for () {
    fn reactions(&self) -> [u64; 6] {
        [0; 6]
    }
}

/// A bonded bar of 40 × 5 shaken disks of radius `r` (seeds 3 and 9) flying at `velocity`:
/// the migration tests' mover, bonds installed within 0.1 r, time step 1.5e-7 s.
pub fn flying_bar(r: f64, velocity: Vec2) -> Scene<FlatJointedMaterial> {
    let mut p = jittered(40, 5, r, 3);
    shake(&mut p, 0.3, 9);
    for v in &mut p.velocity {
        *v += velocity;
    }
    let mut s = Scene::builder(p, material())
        .skin(0.05 * r)
        .time_step(1.5e-7)
        .build()
        .unwrap();
    s.install_bonds_within(0.1 * r).unwrap();
    s
}
