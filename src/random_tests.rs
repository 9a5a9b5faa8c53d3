use super::*;

// Reference values of the four generators this stream replaced (PixelSampler, the dataset's
// Draws, the sensor's NoiseRng, RANSAC's SplitMix64), computed from their formulas at the
// commit before the merge, so that every output that depends on them stays bit-identical.

#[test]
fn pixel_stream_matches_the_path_tracers_former_sampler() {
    let mut s = RandomStream::pixel(7, 12345, 3);
    assert_eq!(s.next_f32(), 10589187.0 / (1u64 << 24) as f32);
    assert_eq!(s.next_f32(), 1852038.0 / (1u64 << 24) as f32);
    s.set_counter(9);
    assert_eq!(s.next_f32(), 4029591.0 / (1u64 << 24) as f32);
    assert_eq!(s.counter(), 10);
}

#[test]
fn keyed_streams_match_the_dataset_and_sensor_generators() {
    let mut d = RandomStream::dataset(1, 2, 3);
    assert_eq!(
        [d.next_u64(), d.next_u64()],
        [13548694552401024199, 18053122006294391720]
    );
    let mut n = RandomStream::sensor(1, 2, 3, 4);
    assert_eq!(
        [n.next_u64(), n.next_u64()],
        [15832675052326420280, 12886459442084120091]
    );
}

#[test]
fn seeded_stream_is_sequential_splitmix64() {
    let mut s = RandomStream::seeded(5);
    assert_eq!(
        [s.next_u64(), s.next_u64()],
        [7134611160154358618, 13877614986023876344]
    );
}

#[test]
fn streams_depend_only_on_their_coordinates() {
    // Any order of evaluation gives the same values: value n is a pure function of (key, n).
    let forward: Vec<u64> = {
        let mut s = RandomStream::pixel(1, 2, 3);
        (0..8).map(|_| s.next_u64()).collect()
    };
    for n in (0..8).rev() {
        let mut s = RandomStream::pixel(1, 2, 3);
        s.set_counter(n);
        assert_eq!(s.next_u64(), forward[n as usize]);
    }
    assert_ne!(
        RandomStream::pixel(1, 2, 3).next_u64(),
        RandomStream::pixel(1, 2, 4).next_u64()
    );
    assert_ne!(
        RandomStream::pixel(1, 2, 3).next_u64(),
        RandomStream::pixel(2, 2, 3).next_u64()
    );
}

#[test]
fn uniforms_and_normals_have_their_moments() {
    // n draws: the mean of U(0,1) has standard error sqrt(1/12/n), the variance of U(0,1)
    // (1/12) has sqrt((1/80 - 1/144)/n); N(0,1): mean sqrt(1/n), variance sqrt(2/n). 4 sigma.
    let n = 200_000;
    let mut s = RandomStream::seeded(42);
    let u: Vec<f64> = (0..n).map(|_| s.next_f64()).collect();
    let mean = u.iter().sum::<f64>() / n as f64;
    let var = u.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    assert!((mean - 0.5).abs() < 4.0 * (1.0 / 12.0 / n as f64).sqrt(), "{mean}");
    assert!(
        (var - 1.0 / 12.0).abs() < 4.0 * ((1.0 / 80.0 - 1.0 / 144.0) / n as f64).sqrt(),
        "{var}"
    );
    let g: Vec<f64> = (0..n).map(|_| s.normal()).collect();
    let mean = g.iter().sum::<f64>() / n as f64;
    let var = g.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    assert!(mean.abs() < 4.0 / (n as f64).sqrt(), "{mean}");
    assert!((var - 1.0).abs() < 4.0 * (2.0 / n as f64).sqrt(), "{var}");
    let f: Vec<f32> = (0..1000).map(|_| s.next_f32()).collect();
    assert!(f.iter().all(|x| (0.0..1.0).contains(x)));
}

#[test]
fn integer_draws_stay_in_range_and_weights_are_respected() {
    let mut s = RandomStream::dataset(9, 0, 1);
    assert!((0..1000).all(|_| (3..=5).contains(&s.int(3, 5))));
    assert!((0..1000).all(|_| s.index(7) < 7 && s.below(7) < 7));
    assert_eq!(s.below(0), 0);
    // weights 1:3, n draws: the count of index 1 is binomial(n, 0.75), sd sqrt(n p q).
    let n = 40_000;
    let ones = (0..n).filter(|_| s.weighted(&[1.0, 3.0]) == 1).count() as f64;
    assert!(
        (ones - 0.75 * n as f64).abs() < 4.0 * (n as f64 * 0.75 * 0.25).sqrt(),
        "{ones}"
    );
}
