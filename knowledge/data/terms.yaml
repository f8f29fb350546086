# Natural-language object terms -> ontology concepts (KnowRob/OpenCyc names).
# Keys are matched case-insensitively after collapsing whitespace; concept names themselves are
# always accepted as they are, so only words that differ from a concept need a line here.
mug: Cup
cup: Cup
cups: Cup
coffee cup: CoffeeCup
coffee mug: DrinkingMug
drinking mug: DrinkingMug
glass: DrinkingGlass
sandwich: Sandwich
sandwiches: Sandwich
sub: Sandwich
bowl: Bowl-Eating
plate: DinnerPlate
fork: Fork-SilverwarePiece
spoon: Spoon-SilverwarePiece
knife: Knife
kettle: Kettle
tray: Tray
sponge: Sponge-CleaningImplement
bottle: Bottle
water: Water
soda: SoftDrink
coke: CocaCola
coffee maker: CoffeeMaker
fridge: Refrigerator
refrigerator: Refrigerator
microwave: MicrowaveOven
apple: EdibleFruit
fruit: Fruit
bread: Bread
cookie: Cookie
snack: Snack
pizza: Pizza
laptop: LaptopComputer
computer: Computer
monitor: ComputerDisplay
mouse: ComputerMouse
keyboard: ComputerKeyboard
phone: Telephone
telephone: Telephone
stapler: Stapler
scissors: Scissors
pen: Pen
pencil: Pencil
marker: Marker-WritingImplement
notepad: Notepad
paper: Paper
book: BookCopy
folder: FileFolder
projector: ProjectionDisplayDevice
screwdriver: Screwdriver
multimeter: Multimeter
towel: Towel
broom: Broom
bucket: Bucket
chair: Chair-PieceOfFurniture
table: Table-PieceOfFurniture
