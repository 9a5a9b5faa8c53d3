use super::*;
use crate::vision::hog::HogFeatureMap;

#[test]
fn window_shape_keeps_the_aspect_and_the_area() {
    // Square objects, 48 cells: 7x7 (49 cells, the nearest square).
    assert_eq!(window_shape(1.0, 48, 3), WindowShape { w_cells: 7, h_cells: 7 });
    // Dalal-Triggs' person, aspect 1/2, 128 cells: 8x16 = 64x128 px.
    let person = window_shape(0.5, 128, 3);
    assert_eq!(
        person,
        WindowShape {
            w_cells: 8,
            h_cells: 16
        }
    );
    assert_eq!(person.window_px(8), [64, 128]);
    assert_eq!(person.blocks(2), [7, 15]);
    // A very flat aspect is held at the 3-cell minimum; a bad aspect counts as square.
    assert_eq!(window_shape(100.0, 48, 3).h_cells, 3);
    assert_eq!(window_shape(f64::NAN, 48, 3), window_shape(1.0, 48, 3));
}

#[test]
fn median_of_odd_and_even_counts() {
    assert_eq!(median(&[3.0, 1.0, 2.0]), Some(2.0));
    assert_eq!(median(&[4.0, 1.0, 3.0, 2.0]), Some(2.5));
    assert_eq!(median(&[f64::NAN, 5.0]), Some(5.0));
    assert_eq!(median(&[]), None);
}

#[test]
fn boxes_are_clipped_to_the_image() {
    assert_eq!(clip_box([-10.0, 5.0, 30.0, 200.0], 100, 50), [0.0, 5.0, 20.0, 45.0]);
    assert_eq!(clip_box([120.0, 0.0, 10.0, 10.0], 100, 50)[2], 0.0);
}

#[test]
fn candidates_are_the_windows_above_threshold_with_their_claimed_boxes() {
    // One level, a 6x5-block map of zeros except block (3, 2) = 1 in its first value; a 1x1
    // filter [1, 0, ...] with bias -0.5 scores +0.5 there and -0.5 elsewhere.
    let mut data = vec![0.0f32; 6 * 5 * 36];
    data[(2 * 6 + 3) * 36] = 1.0;
    let map = HogFeatureMap {
        cells_x: 7,
        cells_y: 6,
        blocks_x: 6,
        blocks_y: 5,
        block_dims: 36,
        data,
    };
    let pyr = HogPyramid {
        levels: vec![super::super::pyramid::HogLevel {
            scale: 1.0,
            width: 56,
            height: 48,
            map,
        }],
        levels_per_octave: 5,
        upsampled: false,
        image_width: 56,
        image_height: 48,
        cell_px: 8,
        block_cells: 2,
    };
    let mut root = LinearFilter::zeros(1, 1, 36);
    root.weights[0] = 1.0;
    let model = CategoryModel {
        name: "thing".into(),
        regressor: None,
        component: 0,
        shape: WindowShape { w_cells: 2, h_cells: 2 },
        context_fraction: 0.25,
        root,
        bias: -0.5,
        platt: PlattScaling::default(),
        facts: TrainingFacts::default(),
    };
    let c = model.candidates(&pyr, 0.0);
    assert_eq!(c.len(), 1);
    assert_eq!((c[0].bx, c[0].by, c[0].raw_score), (3, 2, 0.5));
    // Window [24, 16, 16, 16]; the claimed object is its middle half: [28, 20, 8, 8].
    assert_eq!(c[0].object_box, [28.0, 20.0, 8.0, 8.0]);
    assert_eq!(model.candidates(&pyr, -1.0).len(), 30);
}

#[test]
fn aspect_groups_split_sorted_aspects_into_equal_counts() {
    // 8 aspects, 2 groups: the threshold lies midway between the 4th and 5th sorted values.
    let a = [0.5, 2.0, 0.6, 1.8, 0.7, 1.6, 0.4, 2.2];
    assert_eq!(aspect_thresholds(&a, 2, 1), vec![0.5 * (0.7 + 1.6)]);
    // 3 groups of 8: boundaries after the 2nd and 5th sorted values (8/3 -> 2, 16/3 -> 5).
    let t = aspect_thresholds(&a, 3, 1);
    assert_eq!(t, vec![0.5 * (0.5 + 0.6), 0.5 * (1.6 + 1.8)]);
    // Too few values per group: fewer groups (8 values, at least 3 each: 2 groups).
    assert_eq!(aspect_thresholds(&a, 4, 3).len(), 1);
    assert!(aspect_thresholds(&a, 2, 5).is_empty());
    // Ties cannot make an empty group: equal aspects stay one component.
    assert!(aspect_thresholds(&[1.0; 10], 3, 1).is_empty());
    assert_eq!(aspect_thresholds(&[1.0, 1.0, 1.0, 2.0], 2, 1), Vec::<f64>::new());
    assert_eq!(aspect_thresholds(&[], 2, 1), Vec::<f64>::new());
    // Every value lands in exactly one component's range.
    let ranges: Vec<_> = (0..=t.len()).map(|j| component_range(&t, j)).collect();
    assert_eq!(ranges[0], [None, Some(t[0])]);
    assert_eq!(ranges[2], [Some(t[1]), None]);
    for &v in &a {
        assert_eq!(ranges.iter().filter(|r| in_aspect_range(v, **r)).count(), 1, "{v}");
    }
    let counts: Vec<usize> = ranges
        .iter()
        .map(|r| a.iter().filter(|&&v| in_aspect_range(v, *r)).count())
        .collect();
    assert_eq!(counts, vec![2, 3, 3]);
}

#[test]
fn model_keys_keep_the_first_component_under_the_category_name() {
    assert_eq!(model_key("vehicle", 0), "vehicle");
    assert_eq!(model_key("vehicle", 1), "vehicle.component1");
}
