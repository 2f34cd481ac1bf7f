//! Anti-roll bars (beyond the paper, which has none): a torsion spring across an axle
//! that resists its two wheels' suspensions compressing by different amounts, so the
//! body rolls less in a turn and the axle's share of the load moved across it grows.
//!
//! The bar of stiffness `k_bar` (N/m) adds `k_bar (d_l - d_r)` to the load of the more
//! compressed wheel and takes it from the other (the compressions `d` along the
//! suspension axes, m): it moves load across the axle without changing the axle's sum.
//! The ground only pushes (R3), so a wheel whose spring cannot hold the bar's pull
//! leaves the ground: the bar lifts it (the wheels are massless) until its own spring
//! balances the pull, `Ks d_lifted = k_bar (d_other - d_lifted)`. The bar then
//! pushes the other wheel down by the two springs in series,
//! `k_bar Ks / (k_bar + Ks) d_other`, and the lifted side passes nothing to the body
//! (its spring pushes up what the bar pulls down). A wheel with no ground in reach
//! hangs the same way. At the lift-off point the two forms agree, so the load on the
//! wheel left on the ground is continuous. The bump stop is left out of the lifted
//! wheel's balance: a bar stiff enough to lift a wheel into it is outside the range
//! the presets' springs can hold.

/// The two wheels' loads (N, >= 0) on an axle with an anti-roll bar of `stiffness`
/// (N/m): `springs` are the wheels' Ks (N/m), `compressions` their suspension
/// compressions (m; `None` for a wheel with no ground in reach), `loads` their
/// suspension loads without the bar (N, >= 0), each pair left wheel first. A wheel is
/// lifted where its spring force `Ks d` is less than the bar's pull; a damper taking a
/// load below zero leaves it at zero (R3) without lifting the wheel. With a zero
/// stiffness, or both wheels in the air, the loads come back unchanged.
pub fn anti_roll_bar_loads(
    stiffness: f64,
    springs: [f64; 2],
    compressions: [Option<f64>; 2],
    loads: [f64; 2],
) -> [f64; 2] {
    // The bar against a lifted wheel's spring, in series (N/m).
    let series = |ks: f64| stiffness * ks / (stiffness + ks);
    match compressions {
        [Some(dl), Some(dr)] => {
            let f = stiffness * (dl - dr);
            // Lifted: the spring alone no longer holds the bar's pull, so the wheel
            // hangs above its ground. Decided on the springs, not the dampers: a
            // wheel's damper moves its load, not where it hangs (a damper deciding it
            // let the ground push a wheel that had not yet come down onto it).
            if springs[1] * dr < f {
                [loads[0] + series(springs[1]) * dl, 0.0]
            } else if springs[0] * dl < -f {
                [0.0, loads[1] + series(springs[0]) * dr]
            } else {
                [(loads[0] + f).max(0.0), (loads[1] - f).max(0.0)]
            }
        }
        [Some(dl), None] => [loads[0] + series(springs[1]) * dl, 0.0],
        [None, Some(dr)] => [0.0, loads[1] + series(springs[0]) * dr],
        [None, None] => loads,
    }
}

#[cfg(test)]
mod tests {
    use super::anti_roll_bar_loads;

    const KS: f64 = 30_000.0;

    #[test]
    fn a_bar_moves_load_across_the_axle_and_keeps_its_sum() {
        // 2 cm more compression on the left: 20 000 N/m x 0.02 m = 400 N moved across.
        let [l, r] = anti_roll_bar_loads(
            20_000.0,
            [KS; 2],
            [Some(0.12), Some(0.10)],
            [3600.0, 3000.0],
        );
        assert!(
            (l - 4000.0).abs() < 1e-9 && (r - 2600.0).abs() < 1e-9,
            "{l} {r}"
        );
        assert!((l + r - 6600.0).abs() < 1e-9);
        // Equal compressions twist nothing: the loads are the same bits.
        let same = anti_roll_bar_loads(20_000.0, [KS; 2], [Some(0.1); 2], [3000.0, 2999.0]);
        assert_eq!(same, [3000.0, 2999.0]);
    }

    #[test]
    fn a_wheel_in_the_air_holds_the_bar_on_its_spring_in_series() {
        // Bar and spring both 30 000 N/m: in series 15 000 N/m, times the 0.1 m the
        // wheel on the ground is compressed.
        let [l, r] = anti_roll_bar_loads(KS, [KS; 2], [Some(0.1), None], [3000.0, 0.0]);
        assert!((l - 4500.0).abs() < 1e-9 && r == 0.0, "{l} {r}");
        let [l, r] = anti_roll_bar_loads(KS, [KS; 2], [None, Some(0.1)], [0.0, 3000.0]);
        assert!(l == 0.0 && (r - 4500.0).abs() < 1e-9, "{l} {r}");
        assert_eq!(
            anti_roll_bar_loads(KS, [KS; 2], [None, None], [0.0, 0.0]),
            [0.0, 0.0]
        );
    }

    #[test]
    fn the_load_left_on_the_ground_is_continuous_where_the_bar_lifts_a_wheel() {
        // Spring-only loads Ks d: the right wheel lifts where Ks d_r = k_bar (d_l - d_r),
        // d_r = k_bar d_l / (k_bar + Ks) = 0.05 m for d_l = 0.1 m and k_bar = Ks. Just
        // either side of it the left load differs only by the step in d_r times the
        // bar (1e-9 m x 3e4 N/m = 3e-5 N).
        let left_at = |dr: f64| {
            anti_roll_bar_loads(KS, [KS; 2], [Some(0.1), Some(dr)], [KS * 0.1, KS * dr])[0]
        };
        let (on, off) = (left_at(0.05 + 1e-9), left_at(0.05 - 1e-9));
        assert!((on - off).abs() < 1e-4, "{on} {off}");
        assert!((off - (3000.0 + 1500.0)).abs() < 1e-6, "{off}");
        // The lifted wheel's load is zero, the one still touching is not negative.
        let [_, r] = anti_roll_bar_loads(KS, [KS; 2], [Some(0.1), Some(0.01)], [3000.0, 300.0]);
        assert_eq!(r, 0.0);
    }

    #[test]
    fn a_damper_unloading_a_wheel_does_not_lift_it_off_the_bar() {
        // 0.06 m > the 0.05 m where the spring lets go: still down, though its damper
        // (extending) leaves it 100 N. The bar moves 1200 N across; the right wheel's
        // load stops at zero, the left gets the whole bar force, not the series one.
        let [l, r] = anti_roll_bar_loads(KS, [KS; 2], [Some(0.1), Some(0.06)], [3000.0, 100.0]);
        assert!((l - 4200.0).abs() < 1e-9 && r == 0.0, "{l} {r}");
    }
}
