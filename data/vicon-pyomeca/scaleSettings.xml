<?xml version="1.0" encoding="UTF-8" ?>
<!-- ScaleTool settings (OpenSim 4 format) scaling the macaque-arm model to the human subject of
     data/vicon-pyomeca (markers mapped by macaque-arm.mapping.yaml): nmloop scale, or OpenSim's
     ScaleTool with a model and marker file. The pairs are the mapped markers'; every body is
     scaled uniformly (X Y Z), welded bodies together, as the scaled path surrogate needs
     (neuromuscular_bringup/subject.py). Mass: not given (-1), so the densities are kept. -->
<OpenSimDocument Version="40000">
	<ScaleTool name="pyomeca-subject">
		<mass>-1</mass>
		<height>-1</height>
		<age>-1</age>
		<notes>data/vicon-pyomeca markers_analogs.c3d (pyomeca tests/data, Apache-2.0)</notes>
		<GenericModelMaker>
			<model_file>Unassigned</model_file>
			<marker_set_file>Unassigned</marker_set_file>
		</GenericModelMaker>
		<ModelScaler>
			<apply>true</apply>
			<scaling_order> measurements</scaling_order>
			<MeasurementSet>
				<objects>
					<!-- shoulder centre to elbow centre: the upper arm and, with it, the shoulder girdle (no marker on the subject's scapula or thorax has fewer than 16 frames missing) -->
					<Measurement name="humerus">
						<apply>true</apply>
						<MarkerPairSet>
							<objects>
								<MarkerPair>
									<markers> Shoulder_JC Elbow_JC</markers>
								</MarkerPair>
							</objects>
							<groups />
						</MarkerPairSet>
						<BodyScaleSet>
							<objects>
								<BodyScale name="humerus">
									<axes> X Y Z</axes>
								</BodyScale>
								<BodyScale name="ground">
									<axes> X Y Z</axes>
								</BodyScale>
								<BodyScale name="sternum">
									<axes> X Y Z</axes>
								</BodyScale>
								<BodyScale name="clavicle">
									<axes> X Y Z</axes>
								</BodyScale>
								<BodyScale name="scapula">
									<axes> X Y Z</axes>
								</BodyScale>
							</objects>
							<groups />
						</BodyScaleSet>
					</Measurement>
					<!-- the limblab settings' pair: proximal ulna to the wrist's ulnar side -->
					<Measurement name="ulna">
						<apply>true</apply>
						<MarkerPairSet>
							<objects>
								<MarkerPair>
									<markers> Marker_6 Marker_5</markers>
								</MarkerPair>
							</objects>
							<groups />
						</MarkerPairSet>
						<BodyScaleSet>
							<objects>
								<BodyScale name="ulna1">
									<axes> X Y Z</axes>
								</BodyScale>
								<BodyScale name="ulna">
									<axes> X Y Z</axes>
								</BodyScale>
							</objects>
							<groups />
						</BodyScaleSet>
					</Measurement>
					<!-- elbow centre to radial styloid (limblab's Pronation_Pt1, at the radial head, is not on the subject) -->
					<Measurement name="radius">
						<apply>true</apply>
						<MarkerPairSet>
							<objects>
								<MarkerPair>
									<markers> Elbow_JC Marker_4</markers>
								</MarkerPair>
							</objects>
							<groups />
						</MarkerPairSet>
						<BodyScaleSet>
							<objects>
								<BodyScale name="radius_jcc">
									<axes> X Y Z</axes>
								</BodyScale>
								<BodyScale name="radius">
									<axes> X Y Z</axes>
								</BodyScale>
								<BodyScale name="radius1">
									<axes> X Y Z</axes>
								</BodyScale>
							</objects>
							<groups />
						</BodyScaleSet>
					</Measurement>
					<!-- wrist (radial and ulnar styloid) to the index (limblab scales the hand by a fixed 1.25) -->
					<Measurement name="hand">
						<apply>true</apply>
						<MarkerPairSet>
							<objects>
								<MarkerPair>
									<markers> Marker_4 Marker_1</markers>
								</MarkerPair>
								<MarkerPair>
									<markers> Marker_5 Marker_1</markers>
								</MarkerPair>
							</objects>
							<groups />
						</MarkerPairSet>
						<BodyScaleSet>
							<objects>
								<BodyScale name="hand">
									<axes> X Y Z</axes>
								</BodyScale>
							</objects>
							<groups />
						</BodyScaleSet>
					</Measurement>
				</objects>
				<groups />
			</MeasurementSet>
			<ScaleSet>
				<objects />
				<groups />
			</ScaleSet>
			<marker_file>Unassigned</marker_file>
			<time_range> -1 1000</time_range>
			<preserve_mass_distribution>false</preserve_mass_distribution>
		</ModelScaler>
		<MarkerPlacer>
			<apply>false</apply>
		</MarkerPlacer>
	</ScaleTool>
</OpenSimDocument>
