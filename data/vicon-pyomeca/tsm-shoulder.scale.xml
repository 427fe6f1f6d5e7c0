<?xml version="1.0" encoding="UTF-8" ?>
<!-- ScaleTool settings (OpenSim 4 format) scaling the thoracoscapular shoulder model (body
     tsm-shoulder) to the subject of data/vicon-pyomeca (markers mapped by
     tsm-shoulder.mapping.yaml): nmloop scale, or OpenSim's ScaleTool with a model and a marker
     file. This project's file (Apache-2.0 like the repository).
     GenericModelMaker adds the forearm and hand markers the model lacks (tsm-shoulder.markers.xml).
     ModelScaler: marker pairs whose landmarks are the model's, every body uniformly, the
     frames averaged over the whole recording; no subject mass (densities kept).
     MarkerPlacer: the static pose is the first 0.1 s (the subject standing, the arm down); its
     IK weighs the markers as the study's IKSetup_2019.xml where it names them (aa, ts, ai 0.5,
     the rest 1), the radial styloid 1, the forearm's other markers 0 (a marker without a
     task would weigh 1, OpenSim's default); then every marker that is
     not fixed is moved onto the static pose, as OpenSim's MarkerPlacer does. -->
<OpenSimDocument Version="40000">
	<ScaleTool name="tsm-pyomeca-subject">
		<mass>-1</mass>
		<height>-1</height>
		<age>-1</age>
		<notes>data/vicon-pyomeca markers_analogs.c3d (pyomeca tests/data, Apache-2.0)</notes>
		<GenericModelMaker>
			<model_file>Unassigned</model_file>
			<marker_set_file>tsm-shoulder.markers.xml</marker_set_file>
		</GenericModelMaker>
		<ModelScaler>
			<apply>true</apply>
			<scaling_order> measurements</scaling_order>
			<MeasurementSet>
				<objects>
					<!-- the sternum, IJ to PX (the recorded T1/T10 are not the model's C7/T8); the ScapulothoracicJoint's thoracic ellipsoid scales with the thorax -->
					<Measurement name="thorax">
						<apply>true</apply>
						<MarkerPairSet>
							<objects>
								<MarkerPair>
									<markers> ij px</markers>
								</MarkerPair>
							</objects>
							<groups />
						</MarkerPairSet>
						<BodyScaleSet>
							<objects>
								<BodyScale name="thorax">
									<axes> X Y Z</axes>
								</BodyScale>
							</objects>
							<groups />
						</BodyScaleSet>
					</Measurement>
					<!-- SC to AC -->
					<Measurement name="clavicle">
						<apply>true</apply>
						<MarkerPairSet>
							<objects>
								<MarkerPair>
									<markers> sc ac</markers>
								</MarkerPair>
							</objects>
							<groups />
						</MarkerPairSet>
						<BodyScaleSet>
							<objects>
								<BodyScale name="clavicle">
									<axes> X Y Z</axes>
								</BodyScale>
							</objects>
							<groups />
						</BodyScaleSet>
					</Measurement>
					<!-- the three ISB scapular landmarks, each pair -->
					<Measurement name="scapula">
						<apply>true</apply>
						<MarkerPairSet>
							<objects>
								<MarkerPair>
									<markers> aa ts</markers>
								</MarkerPair>
								<MarkerPair>
									<markers> aa ai</markers>
								</MarkerPair>
								<MarkerPair>
									<markers> ts ai</markers>
								</MarkerPair>
							</objects>
							<groups />
						</MarkerPairSet>
						<BodyScaleSet>
							<objects>
								<BodyScale name="scapula">
									<axes> X Y Z</axes>
								</BodyScale>
							</objects>
							<groups />
						</BodyScaleSet>
					</Measurement>
					<!-- the epicondyles' width, and AC to the elbow centre (the acromion moves little with the arm) -->
					<Measurement name="humerus">
						<apply>true</apply>
						<MarkerPairSet>
							<objects>
								<MarkerPair>
									<markers> EpL EpM</markers>
								</MarkerPair>
								<MarkerPair>
									<markers> ac centelbow</markers>
								</MarkerPair>
							</objects>
							<groups />
						</MarkerPairSet>
						<BodyScaleSet>
							<objects>
								<BodyScale name="humerus">
									<axes> X Y Z</axes>
								</BodyScale>
							</objects>
							<groups />
						</BodyScaleSet>
					</Measurement>
					<!-- elbow centre to the radial styloid: ulna, radius and the hand welded to it -->
					<Measurement name="forearm">
						<apply>true</apply>
						<MarkerPairSet>
							<objects>
								<MarkerPair>
									<markers> centelbow STYLr</markers>
								</MarkerPair>
							</objects>
							<groups />
						</MarkerPairSet>
						<BodyScaleSet>
							<objects>
								<BodyScale name="ulna">
									<axes> X Y Z</axes>
								</BodyScale>
								<BodyScale name="radius">
									<axes> X Y Z</axes>
								</BodyScale>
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
			<time_range> 0 5.79</time_range>
			<preserve_mass_distribution>false</preserve_mass_distribution>
		</ModelScaler>
		<MarkerPlacer>
			<apply>true</apply>
			<IKTaskSet>
				<objects>
					<IKMarkerTask name="ij">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="px">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="c7">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="t8">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="sc">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="ac">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="aa">
						<apply>true</apply>
						<weight>0.5</weight>
					</IKMarkerTask>
					<IKMarkerTask name="ts">
						<apply>true</apply>
						<weight>0.5</weight>
					</IKMarkerTask>
					<IKMarkerTask name="ai">
						<apply>true</apply>
						<weight>0.5</weight>
					</IKMarkerTask>
					<IKMarkerTask name="EpL">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="EpM">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="centijc7">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="centpxt8">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="centelbow">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="STYLr">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="LARM_elb">
						<apply>true</apply>
						<weight>0</weight>
					</IKMarkerTask>
					<IKMarkerTask name="STYLr_up">
						<apply>true</apply>
						<weight>0</weight>
					</IKMarkerTask>
					<IKMarkerTask name="WRIST">
						<apply>true</apply>
						<weight>0</weight>
					</IKMarkerTask>
					<IKMarkerTask name="LARMm">
						<apply>true</apply>
						<weight>0</weight>
					</IKMarkerTask>
					<IKMarkerTask name="LARM_ant">
						<apply>true</apply>
						<weight>0</weight>
					</IKMarkerTask>
					<IKMarkerTask name="INDEX">
						<apply>true</apply>
						<weight>0</weight>
					</IKMarkerTask>
					<IKMarkerTask name="LATH">
						<apply>true</apply>
						<weight>0</weight>
					</IKMarkerTask>
					<IKMarkerTask name="LASTC">
						<apply>true</apply>
						<weight>0</weight>
					</IKMarkerTask>
				</objects>
				<groups />
			</IKTaskSet>
			<marker_file>Unassigned</marker_file>
			<coordinate_file>Unassigned</coordinate_file>
			<time_range> 0 0.1</time_range>
			<max_marker_movement>-1</max_marker_movement>
		</MarkerPlacer>
	</ScaleTool>
</OpenSimDocument>
